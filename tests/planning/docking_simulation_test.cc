#include "core/sim/docking_simulation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "core/common/random.h"
#include "core/geometry/angle.h"
#include "tests/planning/reference_integration.h"

namespace palletdock {
namespace {

// 500 seeded dockings per vehicle model through the docking session (the
// server's loop: first fit, plan, PC-Sliding on odometry fused with
// re-localizations), 2 % slip, 1 % encoder noise, fits with the paper's
// noise: the truck starts 2-5 m before the fork-entry posture, up to a tenth
// of that distance off the pallet axis, turned up to 15 deg, steering up to
// 0.05 1/m; the pallet anywhere in the world. Final errors are the true
// vehicle's at rest against the true pallet's entry posture.
void ExpectDocksPrecisely(VehicleKind vehicle, double drift_gain, double min_precise_share) {
  constexpr int kRuns = 500;
  int precise = 0, docked = 0, no_path = 0;
  std::vector<double> lateral, longitudinal, heading;
  for (int run = 0; run < kRuns; ++run) {
    Rng rng(Rng::Derive(2007, run));
    const Pose2d pallet{rng.Uniform(-10, 10), rng.Uniform(-10, 10), rng.Uniform(-kPi, kPi)};
    DockingSimulationOptions options;
    options.vehicle = vehicle;
    options.seed = run + 1;
    options.disturbance.slip = 0.02;
    options.disturbance.odometry_noise = 0.01;
    options.session.fusion.drift_gain = drift_gain;
    const double distance = rng.Uniform(2.0, 5.0);
    const double back = options.session.goal.standoff + distance;
    const Pose2d local{-back, rng.Uniform(-0.1, 0.1) * distance, DegToRad(rng.Uniform(-15, 15))};
    const Pose2d start_pose = Compose(pallet, local);
    const Posture start{start_pose.x, start_pose.y, start_pose.theta, rng.Uniform(-0.05, 0.05)};
    const StatusOr<DockingSimulationResult> r = SimulateDocking(start, pallet, options);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    // A start from which no path reaches the goal is an abort with its cause.
    if (r->cause == DockEndCause::kNoPath) {
      ++no_path;
      continue;
    }
    const bool ok = r->final_state == DockingState::kDocked;
    docked += ok;
    precise += ok && std::abs(r->final_lateral_error) <= 0.010 &&
               std::abs(r->final_heading_error) <= DegToRad(0.5);
    if (ok) {
      lateral.push_back(std::abs(r->final_lateral_error));
      longitudinal.push_back(std::abs(r->final_longitudinal_error));
      heading.push_back(std::abs(r->final_heading_error));
    }
  }
  // The figures of docs/accuracy.md: median and 99th percentile of the
  // docked runs' |errors|.
  auto quantile = [](std::vector<double> v, double q) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, static_cast<size_t>(q * v.size()))];
  };
  std::printf(
      "%s: %d of %d docked, %d within 10 mm / 0.5 deg, %d without a path; |longitudinal| median "
      "%.1f mm p99 %.1f mm, |lateral| median %.2f mm p99 %.2f mm, |heading| median %.3f deg p99 "
      "%.3f deg\n",
      vehicle == VehicleKind::kForklift ? "forklift" : "diff", docked, kRuns, precise, no_path,
      1e3 * quantile(longitudinal, 0.5), 1e3 * quantile(longitudinal, 0.99),
      1e3 * quantile(lateral, 0.5), 1e3 * quantile(lateral, 0.99), RadToDeg(quantile(heading, 0.5)),
      RadToDeg(quantile(heading, 0.99)));
  EXPECT_GE(precise, min_precise_share * (kRuns - no_path)) << docked << " docked";
  EXPECT_LE(no_path, kRuns / 100);
}

TEST(DockingSimulationTest, ForkliftDocksPrecisely) {
  // The server's defaults: 99.2 % measured (docs/accuracy.md).
  ExpectDocksPrecisely(VehicleKind::kForklift, DockingSessionOptions().fusion.drift_gain, 0.985);
}

TEST(DockingSimulationTest, DifferentialDriveDocksPrecisely) {
  // The 1.1 m mockup's heading drifts faster than the forklift's between the
  // session's fixes: configured with docking.drift_gain 0.01, 95.2 % measured
  // (76 % with the default 0, docs/accuracy.md).
  ExpectDocksPrecisely(VehicleKind::kDifferentialDrive, 0.01, 0.93);
}

// A server short of CPU answers fits late, so the session, which runs one at
// a time, gets about a third of its fixes over the last 1.5 m, each applied
// at its scan's stamp a third of a second after the truck drove on (what
// 100 trucks on 2 cores gave, issue 26). Near the goal such a fix moves the
// estimate by a millimetre or two; the truck must still end within the
// docking bars of the fleet (5 mm lateral, 0.3 deg), judged against the true
// pallet. 200 seeded forklift dockings from the bench's starts (pallet 2.5 to
// 3.5 m ahead, +-0.5 m aside, turned +-0.2 rad), the server's defaults.
// Longitudinal is not judged: the noise model's 5 mm along the pallet is the
// stop's matter, not the steering's.
TEST(DockingSimulationTest, LateFixesStillDockWithinTheBars) {
  constexpr int kRuns = 200;
  int docked = 0, within = 0;
  double worst_lateral = 0.0, worst_heading = 0.0;
  for (int run = 0; run < kRuns; ++run) {
    Rng rng(Rng::Derive(2026, run));
    const Pose2d pallet{rng.Uniform(2.5, 3.5), rng.Uniform(-0.5, 0.5), rng.Uniform(-0.2, 0.2)};
    DockingSimulationOptions options;
    options.seed = run + 1;
    options.localization_latency = 0.3;
    const StatusOr<DockingSimulationResult> r = SimulateDocking({0, 0, 0, 0}, pallet, options);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    if (r->final_state != DockingState::kDocked) continue;
    ++docked;
    worst_lateral = std::max(worst_lateral, std::abs(r->final_lateral_error));
    worst_heading = std::max(worst_heading, std::abs(r->final_heading_error));
    const bool in = std::abs(r->final_lateral_error) <= 0.005 &&
                    std::abs(r->final_heading_error) <= DegToRad(0.3);
    within += in;
    if (!in)
      std::printf("run %d: longitudinal %.2f mm, lateral %.2f mm, heading %.3f deg\n", run,
                  1e3 * r->final_longitudinal_error, 1e3 * r->final_lateral_error,
                  RadToDeg(r->final_heading_error));
  }
  std::printf(
      "late fixes: %d of %d docked, %d within 5 mm / 0.3 deg; worst |lateral| %.2f mm, |heading| "
      "%.3f deg\n",
      docked, kRuns, within, 1e3 * worst_lateral, RadToDeg(worst_heading));
  EXPECT_EQ(docked, kRuns);
  EXPECT_EQ(within, docked);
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

// Without re-localizations the estimate after the first fit is dead
// reckoning: slip-free, noise-free odometry after an exact fit still docks
// exactly; with slip the truck ends where odometry thought the goal was,
// which the test measures as the honest error.
TEST(DockingSimulationTest, OdometryOnlyDriftsWithSlip) {
  DockingSimulationOptions options;
  options.relocalize = false;
  options.localization_longitudinal_sigma = 0.0;
  options.localization_lateral_sigma = 0.0;
  options.localization_heading_sigma = 0.0;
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
  r = SimulateDocking({0, 0, 0, 0}, {3, NAN, 0}, DockingSimulationOptions{});
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  // The approach start would lie behind the truck: the session aborts, no path.
  r = SimulateDocking({0, 0, 0, 0}, {0.2, 0, 0}, DockingSimulationOptions{});
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->final_state, DockingState::kAborted);
  EXPECT_EQ(r->cause, DockEndCause::kNoPath) << r->reason;
  // A pallet outside the prior's search window (+-1 m) is not found: the
  // session aborts after its attempts, with that cause.
  DockingSimulationOptions off;
  off.prior_position_error = 1.5;
  r = SimulateDocking({0, 0, 0, 0}, {3, 0, 0}, off);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->final_state, DockingState::kAborted);
  EXPECT_EQ(r->cause, DockEndCause::kPalletNotFound) << r->reason;
  EXPECT_EQ(r->localizations, off.session.max_localize_attempts);
}

}  // namespace
}  // namespace palletdock
