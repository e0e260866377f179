#include "core/localize/genetic_search.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/geometry/angle.h"
#include "tests/localize/energy_fixture.h"

namespace palletdock {
namespace {

std::vector<Pose2d> UniformPopulation(const SearchRegion& region, int n, Rng& rng) {
  std::vector<Pose2d> initial;
  for (int i = 0; i < n; ++i) {
    const double r = region.radius * std::sqrt(rng.Uniform(0.0, 1.0));
    const double a = rng.Uniform(-kPi, kPi);
    initial.push_back({region.center.x + r * std::cos(a), region.center.y + r * std::sin(a),
                       region.center.theta + rng.Uniform(-region.angle, region.angle)});
  }
  return initial;
}

// Over seeded pallets anywhere in a +-0.5 m, +-45 deg window about the prior,
// the search's best individual lies in the true pose's basin (within 3 cm and
// 2 deg; Nelder-Mead and the fit take it the rest of the way): the paper's
// global stage finds the one pallet the ray caster put there.
TEST(GeneticSearchTest, FindsTheTruePoseInTheWindow) {
  const GeneticSearch search(GeneticSearchOptions{}, NelderMeadOptions{});
  constexpr int kRuns = 20;
  int found = 0;
  for (int run = 0; run < kRuns; ++run) {
    Rng scene_rng(Rng::Derive(77, run));
    const Pose2d truth{scene_rng.Uniform(2.0, 3.5), scene_rng.Uniform(-0.5, 0.5),
                       scene_rng.Uniform(-0.4, 0.4)};
    const KnownPalletScene scene(truth);
    const ModelDistanceField field(scene.model, 0.01, 0.3);
    // The genetic stage works on a wide energy (coarse sigma), as the localizer's.
    const EnergyFunction energy(field, scene.points, 0.04, 1.0);
    const SearchRegion region{
        {truth.x + scene_rng.Uniform(-0.3, 0.3), truth.y + scene_rng.Uniform(-0.3, 0.3),
         truth.theta + scene_rng.Uniform(-0.4, 0.4)},
        0.5,
        DegToRad(45)};
    Rng rng(Rng::Derive(78, run));
    const GeneticSearchSummary summary =
        search.Run(energy, region, UniformPopulation(region, 48, rng), rng);
    ASSERT_EQ(summary.population.size(), 48u);
    const Pose2d best = summary.population.front().pose;
    found += std::hypot(best.x - truth.x, best.y - truth.y) <= 0.03 &&
             std::abs(AngleDifference(best.theta, truth.theta)) <= DegToRad(2.0);
    // Sorted best first; every member inside the region (to rounding: a
    // pose clamped onto the rim may land a few ulps beyond it).
    for (size_t i = 0; i < summary.population.size(); ++i) {
      const Pose2d& p = summary.population[i].pose;
      if (i > 0) {
        EXPECT_LE(summary.population[i - 1].energy, summary.population[i].energy);
      }
      EXPECT_LE(std::hypot(p.x - region.center.x, p.y - region.center.y), region.radius + 1e-9);
      EXPECT_LE(std::abs(AngleDifference(p.theta, region.center.theta)), region.angle + 1e-9);
    }
  }
  std::printf("genetic search: %d of %d best individuals within 3 cm / 2 deg of the truth\n", found,
              kRuns);
  EXPECT_GE(found, kRuns - 1);
}

// `stop` ends the run before the first generation, and the same seed gives
// the same run whether or not a `stop` that never fires is given.
TEST(GeneticSearchTest, StopAndDeterminism) {
  const KnownPalletScene scene({2.8, 0.1, 0.1});
  const ModelDistanceField field(scene.model, 0.01, 0.3);
  const EnergyFunction energy(field, scene.points, 0.04, 1.0);
  const SearchRegion region{{2.9, 0.0, 0.0}, 0.5, 1.0};
  const GeneticSearch search(GeneticSearchOptions{}, NelderMeadOptions{});
  Rng rng0(5);
  const std::vector<Pose2d> initial = UniformPopulation(region, 48, rng0);
  Rng rng1(6);
  const GeneticSearchSummary stopped =
      search.Run(energy, region, initial, rng1, [] { return true; });
  EXPECT_TRUE(stopped.stopped);
  EXPECT_EQ(stopped.generations, 0);
  Rng rng2(7), rng3(7);
  const GeneticSearchSummary a = search.Run(energy, region, initial, rng2);
  const GeneticSearchSummary b = search.Run(energy, region, initial, rng3, [] { return false; });
  ASSERT_EQ(a.population.size(), b.population.size());
  EXPECT_EQ(a.generations, b.generations);
  EXPECT_EQ(a.population.front().energy, b.population.front().energy);
  // Fewer than 2 initial poses: nothing to mate.
  Rng rng4(8);
  EXPECT_EQ(search.Run(energy, region, {Pose2d{2.9, 0, 0}}, rng4).generations, 0);
}

}  // namespace
}  // namespace palletdock
