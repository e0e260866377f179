#include "core/sim/docking_simulation.h"

#include <cmath>
#include <memory>

#include "core/common/option_checks.h"
#include "core/common/random.h"
#include "core/docking/odometry_fusion.h"
#include "core/geometry/angle.h"
#include "core/planning/path_projector.h"

namespace palletdock {
namespace {

// The pose `b` expressed in the frame of `a`.
Pose2d Between(const Posture& a, const Posture& b) {
  const Eigen::Vector2d t = a.pose().InverseTransform({b.x, b.y});
  return {t.x(), t.y(), AngleDifference(b.theta, a.theta)};
}

StatusOr<std::unique_ptr<VehicleModel>> MakeVehicle(const Posture& start,
                                                    const DockingSimulationOptions& options) {
  const std::uint64_t seed = Rng::Derive(options.seed, 1);
  if (options.vehicle == VehicleKind::kDifferentialDrive) {
    DifferentialDriveOptions o = options.differential_drive;
    o.disturbance = options.disturbance;
    StatusOr<DifferentialDriveModel> m = DifferentialDriveModel::Create(start, o, seed);
    if (!m.ok()) return m.status();
    return std::unique_ptr<VehicleModel>(new DifferentialDriveModel(std::move(*m)));
  }
  TricycleForkliftOptions o = options.forklift;
  o.disturbance = options.disturbance;
  StatusOr<TricycleForkliftModel> m = TricycleForkliftModel::Create(start, o, seed);
  if (!m.ok()) return m.status();
  return std::unique_ptr<VehicleModel>(new TricycleForkliftModel(std::move(*m)));
}

}  // namespace

bool DockingSimulationOptions::IsValid(std::string* error) const {
  std::string sub;
  if (!disturbance.IsValid(&sub)) return OptionError(error, sub);
  if (!differential_drive.IsValid(&sub)) return OptionError(error, sub);
  if (!forklift.IsValid(&sub)) return OptionError(error, sub);
  if (!(std::isfinite(localization_period) && localization_period >= 0.0))
    return OptionError(error, "localization_period: must be >= 0");
  if (!(std::isfinite(localization_longitudinal_sigma) && localization_longitudinal_sigma >= 0.0))
    return OptionError(error, "localization_longitudinal_sigma: must be >= 0");
  if (!(std::isfinite(localization_lateral_sigma) && localization_lateral_sigma >= 0.0))
    return OptionError(error, "localization_lateral_sigma: must be >= 0");
  if (!(std::isfinite(localization_heading_sigma) && localization_heading_sigma >= 0.0))
    return OptionError(error, "localization_heading_sigma: must be >= 0");
  if (!(localization_gain > 0.0 && localization_gain <= 1.0))
    return OptionError(error, "localization_gain: must be in (0, 1]");
  if (!(localization_heading_gain > 0.0 && localization_heading_gain <= 1.0))
    return OptionError(error, "localization_heading_gain: must be in (0, 1]");
  if (!(localization_drift_gain >= 0.0 && localization_drift_gain < localization_heading_gain))
    return OptionError(error, "localization_drift_gain: must be in [0, localization_heading_gain)");
  if (!IsPositiveFinite(physics_step)) return OptionError(error, "physics_step: must be positive");
  if (localization_period > 0.0 && localization_period < physics_step)
    return OptionError(error, "localization_period: must be 0 or at least physics_step");
  if (!(IsPositiveFinite(control_period) && control_period >= physics_step))
    return OptionError(error, "control_period: must be at least physics_step");
  if (!(control_jitter >= 0.0 && control_jitter < 1.0))
    return OptionError(error, "control_jitter: must be in [0, 1)");
  if (!IsPositiveFinite(max_time)) return OptionError(error, "max_time: must be positive");
  if (!docking.IsValid(&sub)) return OptionError(error, sub);
  if (!planner.IsValid(&sub)) return OptionError(error, "planner." + sub);
  if (!controller.IsValid(&sub)) return OptionError(error, sub);
  return true;
}

StatusOr<DockingSimulationResult> SimulateDocking(const Posture& start, const Pose2d& pallet,
                                                  const DockingSimulationOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) return Status::InvalidArgument(error);
  if (!start.IsFinite()) return Status::InvalidArgument("start: posture is not finite");
  StatusOr<DockingGoal> goal = ComputeDockingGoal(pallet, options.docking);
  if (!goal.ok()) return goal.status();
  StatusOr<Path> plan = PlanDockingPath(PathSolver(options.planner), start, *goal);
  if (!plan.ok()) return plan.status();
  return SimulatePathFollowing(*plan, options);
}

namespace {

// The controller's options, its stopping lead time the vehicle's drive lag
// when the options say so.
PcSlidingOptions ControllerOptions(const DockingSimulationOptions& options) {
  PcSlidingOptions controller = options.controller;
  if (options.stopping_lag_from_vehicle)
    controller.stopping_lead_time = options.vehicle == VehicleKind::kForklift
                                        ? options.forklift.drive_lag
                                        : options.differential_drive.wheel_lag;
  return controller;
}

// The session's filter (core/docking) with the simulation's gains.
OdometryFusion MakeFusion(const DockingSimulationOptions& options) {
  OdometryFusionOptions fusion_options;
  fusion_options.position_gain = options.localization_gain;
  fusion_options.heading_gain = options.localization_heading_gain;
  fusion_options.drift_gain = options.localization_drift_gain;
  return OdometryFusion(fusion_options);
}

// One control cycle's trace entry: the truth against the plan (`p`), the
// estimate and the command; and the largest true tracking error so far.
void RecordCycle(double time, const Posture& truth, const Posture& estimate,
                 const ControlCommand& c, const PathProjection& p,
                 DockingSimulationResult* result) {
  DockingTrace trace;
  trace.time = time;
  trace.truth = truth;
  trace.estimate = estimate;
  trace.state = c.state;
  trace.s = p.s;
  trace.true_lateral_error = p.lateral_error;
  trace.true_heading_error = p.heading_error;
  trace.estimated_lateral_error = c.lateral_error;
  trace.speed_command = c.speed;
  trace.curvature_command = c.curvature;
  result->trace.push_back(trace);
  if (std::abs(p.lateral_error) > result->max_tracking_error) {
    result->max_tracking_error = std::abs(p.lateral_error);
    result->max_tracking_error_s = p.s;
  }
}

// A simulated re-localization of the `truth`: noise along and across the
// goal's heading (`goal_theta`), and in heading.
Pose2d NoisyFix(const Posture& truth, double goal_theta, const DockingSimulationOptions& options,
                Rng* rng) {
  const double along = rng->Normal(0.0, options.localization_longitudinal_sigma);
  const double across = rng->Normal(0.0, options.localization_lateral_sigma);
  const double c = std::cos(goal_theta), s = std::sin(goal_theta);
  return {truth.x + c * along - s * across, truth.y + s * along + c * across,
          truth.theta + rng->Normal(0.0, options.localization_heading_sigma)};
}

}  // namespace

StatusOr<DockingSimulationResult> SimulatePathFollowing(const Path& plan,
                                                        const DockingSimulationOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) return Status::InvalidArgument(error);
  if (plan.empty()) return Status::InvalidArgument("plan: empty path");
  DockingSimulationResult result;
  result.plan = plan;
  result.goal = plan.End();
  Posture start = plan.start();
  start.kappa = plan.CurvatureAt(0.0);
  StatusOr<PcSlidingController> controller =
      PcSlidingController::Create(result.plan, ControllerOptions(options));
  if (!controller.ok()) return controller.status();
  StatusOr<std::unique_ptr<VehicleModel>> vehicle = MakeVehicle(start, options);
  if (!vehicle.ok()) return vehicle.status();
  VehicleModel& model = **vehicle;

  Rng rng(Rng::Derive(options.seed, 2));
  const PathProjector truth_projector(result.plan);
  // Fed every physics step's odometry.
  OdometryFusion fusion = MakeFusion(options);
  fusion.AddOdometry(0.0, model.odometry().pose());
  Posture estimate = start;
  VehicleCommand command{0.0, start.kappa};
  double time = 0.0, next_control = 0.0;
  double next_fix = options.localization_period;
  double truth_s = 0.0;
  bool finished = false;
  while (time < options.max_time) {
    if (!finished && time >= next_control) {
      estimate.kappa = model.odometry().kappa;
      const ControlCommand c = controller->Update(estimate, time);
      command = {c.speed, c.curvature};
      const Posture truth = model.truth();
      const PathProjection p = truth_projector.Project(truth, truth_s, 0.5);
      truth_s = p.s;
      RecordCycle(time, truth, estimate, c, p, &result);
      if (c.state == DockingState::kDocked || c.state == DockingState::kAborted) {
        finished = true;
        result.final_state = c.state;
        result.reason = c.reason;
        result.duration = time;
      }
      next_control +=
          options.control_period * (1.0 + options.control_jitter * rng.Uniform(-1.0, 1.0));
    }
    model.Step(command, options.physics_step);
    time += options.physics_step;
    const Posture odometry = model.odometry();
    fusion.AddOdometry(time, odometry.pose());
    if (options.localization_period > 0.0 && time >= next_fix) {
      next_fix += options.localization_period;
      fusion.ApplyFix(time, NoisyFix(model.truth(), result.goal.theta, options, &rng));
    }
    const Pose2d fused = fusion.Estimate();
    estimate = {fused.x, fused.y, fused.theta, odometry.kappa};
    // After the last command, let the vehicle come to rest before measuring.
    if (finished && std::abs(model.speed()) < 1e-4) break;
  }
  if (!finished) {
    result.final_state = DockingState::kAborted;
    result.reason = "simulation reached max_time before the controller finished";
    result.duration = time;
  }
  const Pose2d final_error = Between(result.goal, model.truth());
  result.final_longitudinal_error = final_error.x;
  result.final_lateral_error = final_error.y;
  result.final_heading_error = final_error.theta;
  return result;
}

}  // namespace palletdock
