#include "core/localize/nelder_mead.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/geometry/angle.h"
#include "tests/localize/energy_fixture.h"

namespace palletdock {
namespace {

// From starts a few centimetres and a few degrees off, the simplex descends
// into the energy's minimum at the pallet's true pose (the ray caster put the
// points there), and its energy is below the start's.
TEST(NelderMeadTest, ConvergesToTheTruePoseFromNearby) {
  const KnownPalletScene scene({2.5, 0.3, 0.2});
  ASSERT_GT(scene.points.size(), 30u);
  const ModelDistanceField field(scene.model, 0.01, 0.3);
  const EnergyFunction energy(field, scene.points, 0.01, 1.0);
  NelderMeadOptions options;
  options.max_iterations = 400;
  options.energy_tolerance = 1e-10;
  const Pose2d offsets[] = {{0.03, 0.0, 0.0},
                            {0.0, -0.03, 0.0},
                            {0.0, 0.0, 0.05},
                            {-0.02, 0.02, -0.04},
                            {0.025, 0.015, 0.03}};
  for (const Pose2d& d : offsets) {
    const Pose2d start{scene.truth.x + d.x, scene.truth.y + d.y, scene.truth.theta + d.theta};
    const NelderMeadResult r = NelderMeadMinimize(energy, start, options);
    EXPECT_LT(r.energy, energy.Evaluate(start));
    EXPECT_NEAR(r.energy, energy.Evaluate(r.pose), 1e-12) << "the energy reported is the pose's";
    EXPECT_NEAR(r.pose.x, scene.truth.x, 0.003) << d.x << "," << d.y << "," << d.theta;
    EXPECT_NEAR(r.pose.y, scene.truth.y, 0.003) << d.x << "," << d.y << "," << d.theta;
    EXPECT_NEAR(AngleDifference(r.pose.theta, scene.truth.theta), 0.0, DegToRad(0.3));
  }
}

// The iteration cap is a cap: one iteration cannot get as close as many.
TEST(NelderMeadTest, FewerIterationsStopEarlier) {
  const KnownPalletScene scene({3.0, -0.2, -0.1});
  const ModelDistanceField field(scene.model, 0.01, 0.3);
  const EnergyFunction energy(field, scene.points, 0.01, 1.0);
  const Pose2d start{scene.truth.x + 0.03, scene.truth.y - 0.02, scene.truth.theta + 0.04};
  NelderMeadOptions few;
  few.max_iterations = 2;
  NelderMeadOptions many;
  many.max_iterations = 400;
  many.energy_tolerance = 1e-10;
  EXPECT_GT(NelderMeadMinimize(energy, start, few).energy,
            NelderMeadMinimize(energy, start, many).energy);
}

}  // namespace
}  // namespace palletdock
