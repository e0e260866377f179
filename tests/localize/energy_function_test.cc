#include "core/localize/energy_function.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/localize/nelder_mead.h"
#include "tests/localize/energy_fixture.h"

namespace palletdock {
namespace {

// A pallet's points plus a wall of points 3-4 m away from it: the wall is
// beyond the model's distance field at every pose near the pallet.
std::vector<Eigen::Vector2d> WithFarWall(const std::vector<Eigen::Vector2d>& points) {
  std::vector<Eigen::Vector2d> all = points;
  for (int i = 0; i < 200; ++i) all.push_back({0.5 + 0.005 * i, -3.5});
  return all;
}

// Near() leaves out only points that add the same constant at every pose
// within the travel, so the energies differ by one constant there and the
// minimum found from a start is the same.
TEST(EnergyFunctionTest, TheNearEnergyDiffersByAConstantAndHasTheSameMinimum) {
  const KnownPalletScene scene({2.5, 0.3, 0.2});
  const std::vector<Eigen::Vector2d> points = WithFarWall(scene.points);
  const ModelDistanceField field(scene.model, 0.01, 0.3);
  for (const double sigma : {0.01, 0.06}) {  // the fine and the coarse energy
    const EnergyFunction whole(field, points, sigma, 1.0);
    const Pose2d start{scene.truth.x + 0.02, scene.truth.y - 0.02, scene.truth.theta + 0.03};
    std::vector<Eigen::Vector2d> kept;
    const EnergyFunction near = whole.Near(start, kLocalSearchTravel, &kept);
    EXPECT_LT(kept.size(), points.size()) << "the wall is left out";
    EXPECT_GE(kept.size(), scene.points.size()) << "the pallet's points are kept";
    const double offset = whole.Evaluate(start) - near.Evaluate(start);
    for (const Pose2d& d :
         {Pose2d{0.1, 0.0, 0.0}, Pose2d{0.0, -0.2, 0.1}, Pose2d{-0.2, 0.2, -0.3}}) {
      const Pose2d p{start.x + d.x, start.y + d.y, start.theta + d.theta};
      EXPECT_NEAR(whole.Evaluate(p) - near.Evaluate(p), offset, 1e-9) << "sigma " << sigma;
    }
    const NelderMeadResult a = NelderMeadMinimize(whole, start, NelderMeadOptions{});
    const NelderMeadResult b = NelderMeadMinimize(near, start, NelderMeadOptions{});
    EXPECT_NEAR(a.pose.x, b.pose.x, 1e-9);
    EXPECT_NEAR(a.pose.y, b.pose.y, 1e-9);
    EXPECT_NEAR(a.pose.theta, b.pose.theta, 1e-9);
  }
}

// The near energy's evaluations count on its parent's, so a cancel check
// that reads the parent sees them.
TEST(EnergyFunctionTest, NearEvaluationsCountOnTheParent) {
  const KnownPalletScene scene({2.5, 0.3, 0.2});
  const ModelDistanceField field(scene.model, 0.01, 0.3);
  const EnergyFunction whole(field, scene.points, 0.01, 1.0);
  std::vector<Eigen::Vector2d> kept;
  const EnergyFunction near = whole.Near(scene.truth, kLocalSearchTravel, &kept);
  whole.Evaluate(scene.truth);
  near.Evaluate(scene.truth);
  near.Evaluate(scene.truth);
  EXPECT_EQ(whole.evaluations(), 3);
  EXPECT_EQ(near.evaluations(), 3);
}

}  // namespace
}  // namespace palletdock
