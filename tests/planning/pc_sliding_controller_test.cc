#include "core/planning/pc_sliding_controller.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/common/random.h"
#include "core/geometry/angle.h"

namespace palletdock {
namespace {

// An ideal unicycle for the controller alone: it drives exactly the
// commanded speed and curvature, integrated in small exact arcs.
Posture Drive(const Posture& p, double speed, double kappa, double dt) {
  Posture q = p;
  const double ds = speed * dt;
  const double turn = kappa * ds;
  if (std::abs(turn) < 1e-12) {
    q.x += ds * std::cos(p.theta);
    q.y += ds * std::sin(p.theta);
  } else {
    q.x += (std::sin(p.theta + turn) - std::sin(p.theta)) / kappa;
    q.y += (std::cos(p.theta) - std::cos(p.theta + turn)) / kappa;
  }
  q.theta = NormalizeAngle(p.theta + turn);
  q.kappa = kappa;
  return q;
}

Path Reference() {
  StatusOr<Path> path = PathSolver().Solve({0, 0, 0, 0}, {3.0, 0.8, 0.3, 0.0});
  EXPECT_TRUE(path.ok());
  path->Append({0, 0, 0, 0, 0.8});
  return *path;
}

// Runs the loop with random cycle times in [dt_min, dt_max].
ControlCommand RunLoop(PcSlidingController* controller, Posture vehicle, double dt_min,
                       double dt_max, uint64_t seed, double* max_lateral) {
  Rng rng(seed);
  double time = 0.0;
  ControlCommand command;
  for (int cycle = 0; cycle < 20000; ++cycle) {
    command = controller->Update(vehicle, time);
    if (max_lateral) *max_lateral = std::max(*max_lateral, std::abs(command.lateral_error));
    if (command.state == DockingState::kDocked || command.state == DockingState::kAborted) break;
    const double dt = rng.Uniform(dt_min, dt_max);
    // Hold the command over the cycle in fine steps.
    for (int k = 0; k < 10; ++k)
      vehicle = Drive(vehicle, command.speed, command.curvature, dt / 10);
    time += dt;
  }
  return command;
}

TEST(PcSlidingControllerTest, FollowsFromTheStartAndDocks) {
  const Path reference = Reference();
  StatusOr<PcSlidingController> controller = PcSlidingController::Create(reference, {});
  ASSERT_TRUE(controller.ok()) << controller.status().ToString();
  double max_lateral = 0.0;
  Posture vehicle = reference.start();
  const ControlCommand last = RunLoop(&*controller, vehicle, 0.05, 0.05, 1, &max_lateral);
  EXPECT_EQ(last.state, DockingState::kDocked) << last.reason;
  EXPECT_LT(max_lateral, 0.01);
}

TEST(PcSlidingControllerTest, RemovesAnInitialOffsetAtAnIrregularRate) {
  const Path reference = Reference();
  PcSlidingOptions options;
  options.stopping_lead_time = 0.0;  // the ideal vehicle stops at once
  StatusOr<PcSlidingController> controller = PcSlidingController::Create(reference, options);
  ASSERT_TRUE(controller.ok());
  Posture vehicle{0.0, 0.1, DegToRad(-5.0), 0.0};  // 10 cm left, turned away
  Posture last_vehicle = vehicle;
  Rng rng(5);
  double time = 0.0;
  ControlCommand command;
  for (int cycle = 0; cycle < 20000; ++cycle) {
    command = controller->Update(vehicle, time);
    if (command.state == DockingState::kDocked || command.state == DockingState::kAborted) break;
    const double dt = rng.Uniform(0.02, 0.12);
    for (int k = 0; k < 10; ++k)
      vehicle = Drive(vehicle, command.speed, command.curvature, dt / 10);
    time += dt;
    last_vehicle = vehicle;
  }
  ASSERT_EQ(command.state, DockingState::kDocked) << command.reason;
  // The truth here is the ideal vehicle: measure its end against the goal.
  const Posture goal = reference.End();
  const double c = std::cos(goal.theta), s = std::sin(goal.theta);
  const double lateral = -s * (last_vehicle.x - goal.x) + c * (last_vehicle.y - goal.y);
  const double longitudinal = c * (last_vehicle.x - goal.x) + s * (last_vehicle.y - goal.y);
  EXPECT_LT(std::abs(lateral), 0.002);
  EXPECT_LT(std::abs(AngleDifference(last_vehicle.theta, goal.theta)), DegToRad(0.2));
  EXPECT_LT(std::abs(longitudinal), 0.01);
}

// A drive that follows the speed command as a first-order lag rolls on
// after the zero command: the stop is timed by that lag (and half a cycle),
// so the vehicle comes to rest at the end of the path, not past it.
TEST(PcSlidingControllerTest, ALaggingDriveComesToRestAtTheEnd) {
  const Path reference = Reference();
  for (double lag : {0.08, 0.15, 0.3}) {
    for (double cycle : {0.02, 0.05}) {
      PcSlidingOptions options;
      options.stopping_lead_time = lag;
      StatusOr<PcSlidingController> controller = PcSlidingController::Create(reference, options);
      ASSERT_TRUE(controller.ok());
      Posture vehicle = reference.start();
      double speed = 0.0, time = 0.0;
      ControlCommand command;
      const double step = cycle / 20;
      auto drive = [&](double commanded, double kappa) {
        for (int k = 0; k < 20; ++k) {
          speed += (commanded - speed) * (1.0 - std::exp(-step / lag));
          vehicle = Drive(vehicle, speed, kappa, step);
        }
        time += cycle;
      };
      for (int i = 0; i < 10000 && command.state != DockingState::kDocked; ++i) {
        command = controller->Update(vehicle, time);
        drive(command.speed, command.curvature);
      }
      ASSERT_EQ(command.state, DockingState::kDocked);
      for (int i = 0; i < 200; ++i) drive(0.0, command.curvature);
      const Posture end = reference.End();
      const double along =
          std::cos(end.theta) * (vehicle.x - end.x) + std::sin(end.theta) * (vehicle.y - end.y);
      // Half a cycle at the final speed either way, plus the modelling.
      EXPECT_LT(std::abs(along), 0.5 * 0.15 * cycle + 0.001) << "lag " << lag << " cycle " << cycle;
    }
  }
}

TEST(PcSlidingControllerTest, StatesAndFinalCommands) {
  const Path reference = Reference();
  StatusOr<PcSlidingController> controller = PcSlidingController::Create(reference, {});
  ASSERT_TRUE(controller.ok());
  ControlCommand c = controller->Update(reference.start(), 0.0);
  EXPECT_EQ(c.state, DockingState::kFollowing);
  EXPECT_GT(c.speed, 0.0);
  EXPECT_FALSE(controller->last_replan().empty());
  Posture near_end = reference.PostureAt(reference.Length() - 0.3);
  // Jump the estimate close to the end: the projection window follows only
  // nearby, so walk it there.
  for (double s = 0.0; s < reference.Length() - 0.3; s += 0.2)
    controller->Update(reference.PostureAt(s), 1.0);
  c = controller->Update(near_end, 2.0);
  EXPECT_EQ(c.state, DockingState::kFinalApproach);
  c = controller->Update(reference.End(), 3.0);
  EXPECT_EQ(c.state, DockingState::kDocked);
  EXPECT_EQ(c.speed, 0.0);
  EXPECT_EQ(std::string(DockingStateName(c.state)), "docked");
  c = controller->Update(reference.start(), 4.0);
  EXPECT_EQ(c.state, DockingState::kDocked) << "final states stay final";
  EXPECT_EQ(c.speed, 0.0);
}

TEST(PcSlidingControllerTest, AbortsOnTrackingError) {
  StatusOr<PcSlidingController> controller = PcSlidingController::Create(Reference(), {});
  ASSERT_TRUE(controller.ok());
  const ControlCommand c = controller->Update({0.0, 0.5, 0.0, 0.0}, 0.0);
  EXPECT_EQ(c.state, DockingState::kAborted);
  EXPECT_EQ(c.speed, 0.0);
  EXPECT_NE(c.reason.find("tracking error: lateral"), std::string::npos) << c.reason;
}

TEST(PcSlidingControllerTest, AbortsOnTimeout) {
  PcSlidingOptions o;
  o.timeout = 10.0;
  StatusOr<PcSlidingController> controller = PcSlidingController::Create(Reference(), o);
  ASSERT_TRUE(controller.ok());
  EXPECT_EQ(controller->Update({0, 0, 0, 0}, 100.0).state, DockingState::kFollowing);
  const ControlCommand c = controller->Update({0, 0, 0, 0}, 111.0);
  EXPECT_EQ(c.state, DockingState::kAborted);
  EXPECT_NE(c.reason.find("timeout"), std::string::npos) << c.reason;
}

TEST(PcSlidingControllerTest, AbortsAfterInfeasibleReplans) {
  PcSlidingOptions o;
  o.replan.limits.max_curvature_rate = 0.01;  // nothing but straight lines
  o.replan.allow_two_segments = false;
  o.max_consecutive_replan_failures = 2;
  StatusOr<PcSlidingController> controller = PcSlidingController::Create(Reference(), o);
  ASSERT_TRUE(controller.ok());
  const Posture off{0.0, 0.05, 0.0, 0.0};
  EXPECT_EQ(controller->Update(off, 0.0).state, DockingState::kFollowing);
  EXPECT_EQ(controller->Update(off, 0.1).state, DockingState::kFollowing);
  const ControlCommand c = controller->Update(off, 0.2);
  EXPECT_EQ(c.state, DockingState::kAborted);
  EXPECT_NE(c.reason.find("infeasible re-plan 3 cycles in a row"), std::string::npos) << c.reason;
}

TEST(PcSlidingControllerTest, BadInput) {
  PcSlidingOptions o;
  o.lookahead = -1.0;
  StatusOr<PcSlidingController> bad = PcSlidingController::Create(Reference(), o);
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(bad.status().message().find("lookahead"), std::string::npos);
  bad = PcSlidingController::Create(Path({0, 0, 0, 0}, {}), PcSlidingOptions{});
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
  StatusOr<PcSlidingController> controller = PcSlidingController::Create(Reference(), {});
  ASSERT_TRUE(controller.ok());
  const ControlCommand c = controller->Update({NAN, 0, 0, 0}, 0.0);
  EXPECT_EQ(c.state, DockingState::kAborted);
  EXPECT_NE(c.reason.find("not finite"), std::string::npos);
}

}  // namespace
}  // namespace palletdock
