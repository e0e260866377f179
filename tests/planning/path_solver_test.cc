#include "core/planning/path_solver.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/geometry/angle.h"
#include "core/planning/initial_guess_table.h"
#include "tests/planning/reference_integration.h"

namespace palletdock {
namespace {

// The independently integrated end of `path` is within the issue's
// tolerances of `goal`: 1 mm, 1 mrad, 0.001 1/m.
void ExpectReaches(const Path& path, const Posture& goal, const std::string& label) {
  const Posture end = testing::IntegrateRk4(path);
  EXPECT_LE(std::hypot(end.x - goal.x, end.y - goal.y), 1e-3) << label;
  EXPECT_LE(std::abs(AngleDifference(end.theta, goal.theta)), 1e-3) << label;
  EXPECT_LE(std::abs(end.kappa - goal.kappa), 1e-3) << label;
}

TEST(PathSolverTest, PaperFigure11Case) {
  const Posture start{0.0, 0.0, 0.0, 0.0};
  const Posture goal{4.41, 0.98, DegToRad(48.7), 0.1};
  PathSolveSummary summary;
  const StatusOr<Path> path = PathSolver().Solve(start, goal, &summary);
  ASSERT_TRUE(path.ok()) << path.status().ToString();
  ASSERT_EQ(path->segments().size(), 1u);
  EXPECT_EQ(path->segments()[0].a, 0.0);
  ExpectReaches(*path, goal, "figure 11");
  // Much tighter than the issue asks: Newton converges to 1e-8.
  const Posture end = testing::IntegrateRk4(*path, 4000);
  EXPECT_LE(std::hypot(end.x - goal.x, end.y - goal.y), 1e-6);
  EXPECT_LE(std::abs(AngleDifference(end.theta, goal.theta)), 1e-6);
  EXPECT_TRUE(CheckVehicleLimits(*path, PathSolverOptions{}.limits).ok());
}

// 2000 seeded goals over the docking envelope: x 2-6 m, |y| <= 0.6 x,
// |theta| <= 60 deg, |kappa| <= 0.15 1/m, start kappa within +-0.1.
TEST(PathSolverTest, SolvesTheDockingEnvelope) {
  const PathSolver solver;
  std::mt19937_64 rng(20070401);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int solved = 0, infeasible = 0;
  constexpr int kGoals = 2000;
  for (int i = 0; i < kGoals; ++i) {
    const Posture start{0.0, 0.0, 0.0, 0.1 * u(rng)};
    const double x = 4.0 + 2.0 * u(rng);
    const Posture goal{x, 0.6 * x * u(rng), DegToRad(60.0) * u(rng), 0.15 * u(rng)};
    const StatusOr<Path> path = solver.Solve(start, goal);
    if (path.ok()) {
      ++solved;
      ExpectReaches(*path, goal, "goal " + goal.ToString());
      EXPECT_TRUE(CheckVehicleLimits(*path, solver.options().limits).ok());
    } else {
      ++infeasible;
      EXPECT_EQ(path.status().code(), StatusCode::kFailedPrecondition);
      EXPECT_EQ(path.status().message().rfind("infeasible", 0), 0u) << path.status().message();
    }
  }
  EXPECT_GE(solved, kGoals * 999 / 1000) << infeasible << " infeasible";
}

// Poses anywhere around the start, in any frame: whatever the solver
// returns is verified; everything else is a reported infeasibility.
TEST(PathSolverTest, NeverReturnsAWrongPathAnywhere) {
  const PathSolver solver;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 300; ++i) {
    const Posture start{5.0 * u(rng), 5.0 * u(rng), kPi * u(rng), 0.5 * u(rng)};
    const Posture goal{5.0 * u(rng), 5.0 * u(rng), kPi * u(rng), 0.5 * u(rng)};
    const StatusOr<Path> path = solver.Solve(start, goal);
    if (path.ok()) {
      ExpectReaches(*path, goal, start.ToString() + " -> " + goal.ToString());
      EXPECT_TRUE(CheckVehicleLimits(*path, solver.options().limits).ok());
    } else {
      EXPECT_EQ(path.status().code(), StatusCode::kFailedPrecondition) << path.status().ToString();
    }
  }
}

TEST(PathSolverTest, SolutionsDoNotDependOnTheStartFrame) {
  const Posture local_goal{3.0, 1.0, 0.6, -0.05};
  const Pose2d frame{-2.0, 7.0, 2.5};
  const Eigen::Vector2d p = frame.Transform({local_goal.x, local_goal.y});
  const Posture start{frame.x, frame.y, frame.theta, 0.05};
  const Posture goal{p.x(), p.y(), NormalizeAngle(frame.theta + local_goal.theta), -0.05};
  const StatusOr<Path> world = PathSolver().Solve(start, goal);
  const StatusOr<Path> local = PathSolver().Solve({0, 0, 0, 0.05}, local_goal);
  ASSERT_TRUE(world.ok() && local.ok());
  ExpectReaches(*world, goal, "world frame");
  EXPECT_NEAR(world->Length(), local->Length(), 1e-7);
  EXPECT_NEAR(world->segments()[0].b, local->segments()[0].b, 1e-6);
}

TEST(PathSolverTest, TwoSegmentsWhereOneCubicBreaksTheLimits) {
  // Found by sweeping the envelope with a tighter curvature-rate limit: no
  // single cubic keeps |dkappa/ds| <= 6, two through a via posture do.
  PathSolverOptions options;
  options.limits.max_curvature_rate = 6.0;
  const Posture start{0.0, 0.0, 0.0, -0.0820393};
  const Posture goal{2.19598616, 0.90623005, -0.94137442, 0.00074167};
  options.allow_two_segments = false;
  const StatusOr<Path> single = PathSolver(options).Solve(start, goal);
  ASSERT_FALSE(single.ok());
  EXPECT_NE(single.status().message().find("max_curvature_rate"), std::string::npos)
      << single.status().message();
  options.allow_two_segments = true;
  PathSolveSummary summary;
  const StatusOr<Path> two = PathSolver(options).Solve(start, goal, &summary);
  ASSERT_TRUE(two.ok()) << two.status().ToString();
  EXPECT_EQ(two->segments().size(), 2u);
  EXPECT_NE(summary.method.find("two segments"), std::string::npos);
  ExpectReaches(*two, goal, "two segments");
  EXPECT_TRUE(CheckVehicleLimits(*two, options.limits).ok());
  // Curvature is continuous where the segments meet.
  const CurvatureSegment& first = two->segments()[0];
  EXPECT_NEAR(first.Curvature(first.length), two->segments()[1].a, 1e-12);
}

TEST(PathSolverTest, WarmStartReachesTheSameGoal) {
  const Posture start{0.0, 0.0, 0.0, 0.02};
  const Posture goal{0.6, 0.05, 0.1, 0.0};
  const PathSolver solver;
  const StatusOr<Path> cold = solver.Solve(start, goal);
  ASSERT_TRUE(cold.ok());
  const Posture nearby{0.61, 0.052, 0.11, 0.0};
  PathSolveSummary summary;
  const StatusOr<Path> warm = solver.Solve(start, nearby, cold->segments()[0], &summary);
  ASSERT_TRUE(warm.ok());
  EXPECT_EQ(summary.method, "warm start");
  EXPECT_LE(summary.newton_iterations, 3);
  ExpectReaches(*warm, nearby, "warm start");
}

TEST(PathSolverTest, BadInputIsNamed) {
  const PathSolver solver;
  const Posture start{0, 0, 0, 0};
  StatusOr<Path> r = solver.Solve({std::nan(""), 0, 0, 0}, {3, 0, 0, 0});
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("start.x"), std::string::npos);
  r = solver.Solve(start, {3, 0, 0, INFINITY});
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("goal.kappa"), std::string::npos);
  r = solver.Solve(start, {0.001, 0, 1.0, 0});
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("degenerate"), std::string::npos);
  r = solver.Solve(start, {1000, 0, 0, 0});
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("max_distance"), std::string::npos);
}

TEST(PathSolverTest, LimitsThatMakeTheGoalInfeasibleAreReported) {
  PathSolverOptions options;
  options.limits.max_curvature = 0.05;
  StatusOr<Path> r = PathSolver(options).Solve({0, 0, 0, 0}, {4.41, 0.98, 0.85, 0.1});
  EXPECT_EQ(r.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(r.status().message().find("goal.kappa"), std::string::npos) << r.status().message();
  options.limits.max_curvature = 0.2;
  r = PathSolver(options).Solve({0, 0, 0, 0}, {4.41, 0.98, 0.85, 0.1});
  EXPECT_EQ(r.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(r.status().message().rfind("infeasible", 0), 0u) << r.status().message();
  // A goal right beside the start, facing back: no forward path within the
  // default limits.
  r = PathSolver().Solve({0, 0, 0, 0}, {0.0, 0.2, kPi, 0.0});
  EXPECT_EQ(r.status().code(), StatusCode::kFailedPrecondition) << r.status().ToString();
  options = PathSolverOptions{};
  options.max_length_ratio = 0.5;
  r = PathSolver(options).Solve({0, 0, 0, 0}, {3, 0, 0, 0});
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("max_length_ratio"), std::string::npos);
}

TEST(InitialGuessTableTest, CoversTheTableAndScales) {
  const InitialGuessTable& table = InitialGuessTable::Default();
  EXPECT_GE(table.solved_cells(), table.bearing_cells() * table.heading_cells() * 9 / 10);
  // A zero-curvature problem scaled from a cell: the lookup is (nearly) its
  // solution, so Newton needs at most a couple of iterations.
  SegmentProblem problem;
  problem.x = 3.0 * std::cos(0.35);
  problem.y = 3.0 * std::sin(0.35);
  problem.theta = 0.61;
  const std::optional<KnotGuess> guess = table.Lookup(problem);
  ASSERT_TRUE(guess.has_value());
  const SegmentNewtonResult r = SolveSegmentNewton(problem, *guess, SegmentNewtonOptions{});
  EXPECT_TRUE(r.converged);
  EXPECT_LE(r.iterations, 3);
  problem.theta = 3.0;  // outside the table
  EXPECT_FALSE(table.Lookup(problem).has_value());
}

// Each end error against its own tolerance (issue 27): the curvature error
// (1/m) was held to the heading tolerance (rad), so a loose heading tolerance
// let a wrong end curvature through, and a tight one refused a right one.
TEST(PathSolverTest, CurvatureHasItsOwnAcceptanceTolerance) {
  PathSolverOptions options;
  options.acceptance_heading_tolerance = 0.01;    // rad, loose
  options.acceptance_curvature_tolerance = 1e-5;  // 1/m, tight
  PathSolveSummary summary;
  summary.curvature_error = 0.005;  // 1/m: beyond its tolerance, within the heading's
  EXPECT_FALSE(WithinAcceptance(summary, options));
  summary.curvature_error = 5e-6;
  EXPECT_TRUE(WithinAcceptance(summary, options));

  options.acceptance_heading_tolerance = 1e-6;    // rad, tight
  options.acceptance_curvature_tolerance = 1e-2;  // 1/m, loose
  summary.curvature_error = 1e-4;                 // within its tolerance, beyond the heading's
  EXPECT_TRUE(WithinAcceptance(summary, options));
  summary.heading_error = 2e-6;
  EXPECT_FALSE(WithinAcceptance(summary, options));
  summary.heading_error = 0.0;
  summary.position_error = 2e-5;  // beyond acceptance_position_tolerance (1e-5 m)
  EXPECT_FALSE(WithinAcceptance(summary, options));

  // A solve with the tolerances apart still verifies its path against both,
  // and the option is checked by name.
  PathSolveSummary solved;
  const StatusOr<Path> path =
      PathSolver(options).Solve({0, 0, 0, 0}, {3.0, 0.5, 0.3, 0.1}, &solved);
  ASSERT_TRUE(path.ok()) << path.status().ToString();
  EXPECT_LE(solved.curvature_error, options.acceptance_curvature_tolerance);
  EXPECT_LE(solved.heading_error, options.acceptance_heading_tolerance);
  options.acceptance_curvature_tolerance = 0.0;
  const StatusOr<Path> refused = PathSolver(options).Solve({0, 0, 0, 0}, {3.0, 0.5, 0.3, 0.1});
  EXPECT_EQ(refused.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(refused.status().message().find("acceptance_curvature_tolerance"), std::string::npos);
}

}  // namespace
}  // namespace palletdock
