#include "core/localize/genetic_search.h"

#include <algorithm>
#include <cmath>

#include "core/localize/nelder_mead.h"

namespace palletdock {
namespace {

bool Better(const Individual& a, const Individual& b) { return a.energy < b.energy; }

// Parent-centric normal crossover: a child near `parent`, spread by the
// distance to `other` gene by gene (the heading difference taken the short way).
Pose2d ParentCentricChild(const Pose2d& parent, const Pose2d& other, double eta, Rng& rng) {
  const double sx = std::abs(other.x - parent.x) / eta;
  const double sy = std::abs(other.y - parent.y) / eta;
  const double st = std::abs(AngleDifference(other.theta, parent.theta)) / eta;
  return {parent.x + sx * rng.Normal(), parent.y + sy * rng.Normal(),
          NormalizeAngle(parent.theta + st * rng.Normal())};
}

// Trial poses are compared with headings weighted as if a radian were this
// many metres: about a pallet's half length, where a turn moves the far
// blocks as much as the shift would.
constexpr double kHeadingMetres = 0.5;

double PoseDistance(const Pose2d& a, const Pose2d& b) {
  const double dt = kHeadingMetres * AngleDifference(a.theta, b.theta);
  return std::sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) + dt * dt);
}

// Restricted tournament replacement (Harik 1995): of `window` members drawn at
// random, the one most like the child. A child then competes only with its
// own niche, so distinct optima (another pallet, a box beside) survive side by
// side instead of the first good basin taking the whole population.
size_t NearestInWindow(const std::vector<Individual>& population, const Pose2d& child, int window,
                       Rng& rng) {
  size_t best = rng.UniformIndex(population.size());
  double best_distance = PoseDistance(population[best].pose, child);
  for (int k = 1; k < window; ++k) {
    const size_t i = rng.UniformIndex(population.size());
    const double d = PoseDistance(population[i].pose, child);
    if (d < best_distance) {
      best = i;
      best_distance = d;
    }
  }
  return best;
}

}  // namespace

GeneticSearch::GeneticSearch(const GeneticSearchOptions& options,
                             const NelderMeadOptions& nelder_mead)
    : options_(options), nelder_mead_(nelder_mead) {}

GeneticSearchSummary GeneticSearch::Run(const EnergyFunction& energy, const SearchRegion& region,
                                        std::vector<Pose2d> initial, Rng& rng,
                                        const std::function<bool()>& stop) const {
  GeneticSearchSummary summary;
  std::vector<Individual>& population = summary.population;
  population.reserve(initial.size());
  for (const Pose2d& p : initial) {
    const Pose2d clamped = region.Clamp(p);
    population.push_back({clamped, energy.Evaluate(clamped)});
  }
  const size_t n = population.size();
  if (n < 2) return summary;

  auto worst_index = [&population]() {
    return static_cast<size_t>(std::max_element(population.begin(), population.end(), Better) -
                               population.begin());
  };
  double best = std::min_element(population.begin(), population.end(), Better)->energy;
  int stall = 0;
  std::vector<Individual> children;
  auto stopped = [&] {
    if (!summary.stopped && stop && stop()) summary.stopped = true;
    return summary.stopped;
  };
  for (int generation = 0; generation < options_.max_generations; ++generation) {
    if (stopped()) break;
    children.clear();
    for (int m = 0; m < options_.matings_per_generation; ++m) {
      const size_t i = rng.UniformIndex(n);
      size_t j = rng.UniformIndex(n - 1);
      if (j >= i) ++j;
      for (const auto& [parent, other] : {std::pair{i, j}, std::pair{j, i}}) {
        const Pose2d child = region.Clamp(ParentCentricChild(
            population[parent].pose, population[other].pose, options_.pnx_eta, rng));
        children.push_back({child, energy.Evaluate(child)});
      }
    }
    // Local search on the best children: Lamarckian, the polished pose is what
    // competes for a place in the population.
    const int local = std::min<int>(options_.local_searches_per_generation, children.size());
    std::partial_sort(children.begin(), children.begin() + local, children.end(), Better);
    for (int k = 0; k < local && !stopped(); ++k) {
      // Over the points near the child only (the same minimum); the energy
      // that competes is the whole region's, which differs by a constant.
      std::vector<Eigen::Vector2d> near;
      const NelderMeadResult polished = NelderMeadMinimize(
          energy.Near(children[k].pose, kLocalSearchTravel, &near), children[k].pose, nelder_mead_);
      if (!region.Contains(polished.pose)) continue;
      const double polished_energy = energy.Evaluate(polished.pose);
      if (polished_energy < children[k].energy)
        children[k] = {region.Clamp(polished.pose), polished_energy};
    }
    for (const Individual& child : children) {
      const size_t w =
          options_.replacement_window > 0
              ? NearestInWindow(population, child.pose, options_.replacement_window, rng)
              : worst_index();
      if (child.energy < population[w].energy) population[w] = child;
    }
    ++summary.generations;
    const double new_best = std::min_element(population.begin(), population.end(), Better)->energy;
    if (new_best < best - options_.stall_tolerance * std::abs(best)) {
      best = new_best;
      stall = 0;
    } else if (++stall >= options_.stall_generations) {
      summary.stalled = true;
      break;
    }
  }
  std::sort(population.begin(), population.end(), Better);
  return summary;
}

}  // namespace palletdock
