#ifndef PALLETDOCK_CORE_LOCALIZE_GENETIC_SEARCH_H_
#define PALLETDOCK_CORE_LOCALIZE_GENETIC_SEARCH_H_

#include <functional>
#include <vector>

#include "core/common/random.h"
#include "core/geometry/pose2d.h"
#include "core/localize/energy_function.h"
#include "core/localize/localizer_options.h"
#include "core/localize/search_region.h"

namespace palletdock {

struct Individual {
  Pose2d pose;
  double energy = 0.0;
};

struct GeneticSearchSummary {
  std::vector<Individual> population;  // final population, best (lowest energy) first
  int generations = 0;
  bool stalled = false;  // stopped because the best stopped improving
  bool stopped = false;  // stopped because `stop` said so
};

// Real-coded steady-state genetic algorithm after Ballester & Carter (2003):
// parents drawn uniformly at random (no fitness bias, which keeps several
// optima alive), parent-centric normal crossover (each child is drawn about
// one parent with a spread of |p1 - p2| / eta per gene), and each child
// replaces the worst member when it is better. Nelder-Mead then polishes the
// best children of every generation (as the paper does).
class GeneticSearch {
 public:
  GeneticSearch(const GeneticSearchOptions& options, const NelderMeadOptions& nelder_mead);

  // `initial` poses (at least 2) are clamped into `region` and evaluated.
  // `stop`, when set, is asked before each generation and each local search;
  // true ends the run there (the population is then as far as it got). It
  // draws no random numbers, so a run it never stops is the same run.
  GeneticSearchSummary Run(const EnergyFunction& energy, const SearchRegion& region,
                           std::vector<Pose2d> initial, Rng& rng,
                           const std::function<bool()>& stop = nullptr) const;

 private:
  GeneticSearchOptions options_;
  NelderMeadOptions nelder_mead_;
};

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_LOCALIZE_GENETIC_SEARCH_H_
