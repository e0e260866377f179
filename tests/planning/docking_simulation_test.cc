#include "core/sim/docking_simulation.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/common/random.h"
#include "core/geometry/angle.h"
#include "tests/planning/reference_integration.h"

namespace palletdock {
namespace {

// 500 seeded dockings per vehicle model, 2 % slip, 1 % encoder noise: the
// truck starts 2-5 m before the fork-entry posture, up to a tenth of that
// distance off the pallet axis, turned up to 15 deg, steering up to
// 0.05 1/m; the pallet anywhere in the world. Final errors are the true
// vehicle's against the entry posture.
void ExpectDocksPrecisely(VehicleKind vehicle) {
  constexpr int kRuns = 500;
  int precise = 0, docked = 0;
  for (int run = 0; run < kRuns; ++run) {
    Rng rng(Rng::Derive(2007, run));
    const Pose2d pallet{rng.Uniform(-10, 10), rng.Uniform(-10, 10), rng.Uniform(-kPi, kPi)};
    DockingSimulationOptions options;
    options.vehicle = vehicle;
    options.seed = run + 1;
    options.disturbance.slip = 0.02;
    options.disturbance.odometry_noise = 0.01;
    const double distance = rng.Uniform(2.0, 5.0);
    const double back = options.docking.standoff + distance;
    const Pose2d local{-back, rng.Uniform(-0.1, 0.1) * distance, DegToRad(rng.Uniform(-15, 15))};
    const Pose2d start_pose = Compose(pallet, local);
    const Posture start{start_pose.x, start_pose.y, start_pose.theta, rng.Uniform(-0.05, 0.05)};
    const StatusOr<DockingSimulationResult> r = SimulateDocking(start, pallet, options);
    if (!r.ok()) {
      EXPECT_EQ(r.status().code(), StatusCode::kFailedPrecondition) << r.status().ToString();
      continue;
    }
    docked += r->final_state == DockingState::kDocked;
    precise += r->final_state == DockingState::kDocked &&
               std::abs(r->final_lateral_error) <= 0.010 &&
               std::abs(r->final_heading_error) <= DegToRad(0.5);
  }
  EXPECT_GE(precise, kRuns * 99 / 100) << docked << " docked";
}

TEST(DockingSimulationTest, ForkliftDocksPrecisely) {
  ExpectDocksPrecisely(VehicleKind::kForklift);
}

TEST(DockingSimulationTest, DifferentialDriveDocksPrecisely) {
  ExpectDocksPrecisely(VehicleKind::kDifferentialDrive);
}

// The paper's Fig. 11 case on its differential-drive mockup.
TEST(DockingSimulationTest, PaperFigure11ClosedLoop) {
  const StatusOr<Path> plan = PathSolver().Solve({0, 0, 0, 0}, {4.41, 0.98, DegToRad(48.7), 0.1});
  ASSERT_TRUE(plan.ok());
  DockingSimulationOptions options;
  options.vehicle = VehicleKind::kDifferentialDrive;
  const StatusOr<DockingSimulationResult> r = SimulatePathFollowing(*plan, options);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->final_state, DockingState::kDocked) << r->reason;
  EXPECT_LT(std::abs(r->final_lateral_error), 0.01);
  EXPECT_LT(std::abs(r->final_heading_error), DegToRad(1.0));
  EXPECT_LT(r->max_tracking_error, 0.03);
  ASSERT_FALSE(r->trace.empty());
  // The trace is monotone in time and its last true posture is near the goal.
  for (size_t i = 1; i < r->trace.size(); ++i) EXPECT_GT(r->trace[i].time, r->trace[i - 1].time);
  EXPECT_NEAR(r->trace.back().truth.x, 4.41, 0.05);
}

// Without fixes the estimate is dead reckoning: slip-free, noise-free
// odometry still docks exactly; with slip the truck ends where odometry
// thought the goal was, which the test measures as the honest error.
TEST(DockingSimulationTest, OdometryOnlyDriftsWithSlip) {
  DockingSimulationOptions options;
  options.localization_period = 0.0;
  options.disturbance.slip = 0.0;
  options.disturbance.odometry_noise = 0.0;
  options.disturbance.steering_encoder_noise = 0.0;
  const Pose2d pallet{4.0, 0.3, 0.1};
  StatusOr<DockingSimulationResult> r = SimulateDocking({0, 0, 0, 0}, pallet, options);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->final_state, DockingState::kDocked);
  EXPECT_LT(std::abs(r->final_lateral_error), 0.002);
  options.disturbance.slip = 0.02;
  r = SimulateDocking({0, 0, 0, 0}, pallet, options);
  ASSERT_TRUE(r.ok());
  // Slip shortens the true travel: the truck stops short of the goal.
  EXPECT_LT(r->final_longitudinal_error, -0.005);
}

TEST(DockingSimulationTest, BadInput) {
  DockingSimulationOptions options;
  options.control_period = 0.0;
  StatusOr<DockingSimulationResult> r = SimulateDocking({0, 0, 0, 0}, {3, 0, 0}, options);
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("control_period"), std::string::npos);
  r = SimulateDocking({0, 0, NAN, 0}, {3, 0, 0}, DockingSimulationOptions{});
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  // The entry lies behind the truck: no forward path.
  r = SimulateDocking({0, 0, 0, 0}, {0.2, 0, 0}, DockingSimulationOptions{});
  EXPECT_EQ(r.status().code(), StatusCode::kFailedPrecondition);
}

}  // namespace
}  // namespace palletdock
