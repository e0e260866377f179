#include "core/planning/docking_goal.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/geometry/angle.h"
#include "tests/planning/reference_integration.h"

namespace palletdock {
namespace {

TEST(DockingGoalTest, EntryIsOnThePalletAxisInFrontOfTheFace) {
  DockingGoalOptions o;
  o.standoff = 0.3;
  o.final_approach_length = 0.8;
  const StatusOr<DockingGoal> goal = ComputeDockingGoal({3.0, 1.0, kPi / 2.0}, o);
  ASSERT_TRUE(goal.ok());
  // The pallet's x axis points along +y here, so "in front" is lower y.
  EXPECT_NEAR(goal->entry.x, 3.0, 1e-12);
  EXPECT_NEAR(goal->entry.y, 0.7, 1e-12);
  EXPECT_NEAR(goal->entry.theta, kPi / 2.0, 1e-12);
  EXPECT_EQ(goal->entry.kappa, 0.0);
  EXPECT_NEAR(goal->approach_start.x, 3.0, 1e-12);
  EXPECT_NEAR(goal->approach_start.y, -0.1, 1e-12);
  EXPECT_EQ(goal->final_approach_length, 0.8);
}

TEST(DockingGoalTest, PathEndsWithTheStraightApproach) {
  const StatusOr<DockingGoal> goal = ComputeDockingGoal({4.0, 0.5, 0.3}, DockingGoalOptions{});
  ASSERT_TRUE(goal.ok());
  const StatusOr<Path> path = PlanDockingPath(PathSolver(), {0, 0, 0, 0.02}, *goal);
  ASSERT_TRUE(path.ok()) << path.status().ToString();
  const CurvatureSegment& last = path->segments().back();
  EXPECT_EQ(last.a, 0.0);
  EXPECT_EQ(last.b, 0.0);
  EXPECT_EQ(last.c, 0.0);
  EXPECT_EQ(last.d, 0.0);
  EXPECT_NEAR(last.length, DockingGoalOptions{}.final_approach_length, 1e-12);
  const Posture end = testing::IntegrateRk4(*path);
  EXPECT_NEAR(end.x, goal->entry.x, 1e-4);
  EXPECT_NEAR(end.y, goal->entry.y, 1e-4);
  EXPECT_NEAR(AngleDifference(end.theta, goal->entry.theta), 0.0, 1e-4);
  EXPECT_NEAR(end.kappa, 0.0, 1e-9);
}

TEST(DockingGoalTest, BadInputIsNamed) {
  DockingGoalOptions o;
  o.final_approach_length = -1.0;
  StatusOr<DockingGoal> goal = ComputeDockingGoal({1, 0, 0}, o);
  EXPECT_NE(goal.status().message().find("final_approach_length"), std::string::npos);
  goal = ComputeDockingGoal({NAN, 0, 0}, DockingGoalOptions{});
  EXPECT_NE(goal.status().message().find("pallet"), std::string::npos);
  // A pallet behind the truck: no forward path, and the reason names the
  // approach start.
  const StatusOr<DockingGoal> behind = ComputeDockingGoal({-1.0, 0, 0}, DockingGoalOptions{});
  ASSERT_TRUE(behind.ok());
  const StatusOr<Path> path = PlanDockingPath(PathSolver(), {0, 0, 0, 0}, *behind);
  EXPECT_FALSE(path.ok());
  EXPECT_NE(path.status().message().find("approach start"), std::string::npos);
  const StatusOr<Path> bad = PlanDockingPath(PathSolver(), {0, NAN, 0, 0}, *behind);
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(bad.status().message().find("start.y"), std::string::npos);
}

// The largest |kappa| and |dkappa/ds| of a path sampled every millimetre
// with finite differences: a check independent of the exact extrema the
// solver's limit check finds from the cubic's roots.
struct SampledLimits {
  double max_curvature = 0.0;
  double max_rate = 0.0;
};
SampledLimits Sample(const Path& path) {
  SampledLimits out;
  constexpr double kStep = 1e-3;
  double previous = path.CurvatureAt(0.0);
  for (double s = kStep; s <= path.Length(); s += kStep) {
    const double kappa = path.CurvatureAt(s);
    out.max_curvature = std::max(out.max_curvature, std::abs(kappa));
    out.max_rate = std::max(out.max_rate, std::abs(kappa - previous) / kStep);
    previous = kappa;
  }
  return out;
}

// Issue 26: a docking restarted on another server from where the truck
// stands, close to the pallet and on a curve, got "approach start:
// infeasible: |dkappa/ds| reaches 46.87 1/m^2 at s = 0.000 m". From every
// posture along a docking path (a truck that stopped there, its steering as
// it was, a few millimetres and tenths of a degree off the path) a new
// path is found, ends at the entry (integrated by Runge-Kutta) and keeps
// the limits (sampled).
TEST(DockingGoalTest, RestartFromAnyPostureAlongTheApproachHasAPath) {
  const VehicleLimits limits;
  const PathSolver solver;
  int restarts = 0, shortened = 0;
  for (const Pose2d pallet : {Pose2d{3.0, 0.4, 0.15}, Pose2d{2.6, -0.45, -0.2},
                              Pose2d{3.5, 0.5, 0.2}, Pose2d{2.5, 0.3, -0.1}}) {
    const StatusOr<DockingGoal> goal = ComputeDockingGoal(pallet, DockingGoalOptions{});
    ASSERT_TRUE(goal.ok());
    const StatusOr<Path> first = PlanDockingPath(solver, {0, 0, 0, 0}, *goal);
    ASSERT_TRUE(first.ok()) << first.status().ToString();
    // Stop anywhere until half a metre before the entry. Nearer, a few
    // millimetres aside are more than a forward path can remove within
    // limits.max_curvature_rate (4 mm and 0.17 deg at 0.28 m need 12
    // 1/m^2): the truck would have to back off (docs/operations.md).
    for (double s = 0.05; s < first->Length() - 0.5; s += 0.05) {
      Posture stop = first->PostureAt(s);
      const int side = restarts % 3 - 1;  // -1, 0, 1
      stop.x -= 0.004 * side * std::sin(stop.theta);
      stop.y += 0.004 * side * std::cos(stop.theta);
      stop.theta += 0.003 * side;
      ++restarts;
      const StatusOr<Path> path = PlanDockingPath(solver, stop, *goal);
      ASSERT_TRUE(path.ok()) << "from s = " << s << " of " << first->Length()
                             << " m, kappa = " << stop.kappa << ": " << path.status().ToString();
      if (path->segments().back().length < goal->final_approach_length - 1e-9) ++shortened;
      const Posture end = testing::IntegrateRk4(*path);
      EXPECT_NEAR(end.x, goal->entry.x, 1e-4) << "from s = " << s;
      EXPECT_NEAR(end.y, goal->entry.y, 1e-4) << "from s = " << s;
      EXPECT_NEAR(AngleDifference(end.theta, goal->entry.theta), 0.0, 1e-4) << "from s = " << s;
      EXPECT_NEAR(end.kappa, 0.0, 1e-6) << "from s = " << s;
      EXPECT_NEAR(path->CurvatureAt(0.0), stop.kappa, 1e-9) << "from s = " << s;
      const SampledLimits sampled = Sample(*path);
      EXPECT_LE(sampled.max_curvature, limits.max_curvature + 1e-9) << "from s = " << s;
      EXPECT_LE(sampled.max_rate, limits.max_curvature_rate + 1e-3) << "from s = " << s;
    }
  }
  // The case of the issue occurs: near the pallet the straight is shortened.
  EXPECT_GT(shortened, 0);
  EXPECT_GT(restarts, 100);
}

}  // namespace
}  // namespace palletdock
