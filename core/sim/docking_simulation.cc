#include "core/sim/docking_simulation.h"

#include <cmath>
#include <memory>
#include <optional>
#include <utility>
#include <variant>

#include "core/common/option_checks.h"
#include "core/common/random.h"
#include "core/docking/docking_session.h"
#include "core/docking/odometry_fusion.h"
#include "core/geometry/angle.h"
#include "core/localize/localizer.h"
#include "core/model/builtin_models.h"
#include "core/planning/docking_goal.h"
#include "core/planning/path_projector.h"
#include "core/planning/pc_sliding_controller.h"
#include "core/sim/lidar_simulator.h"
#include "core/sim/scanner.h"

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

// The simulated vehicle's drive lag, which a truck declares in its start.
double VehicleLag(const DockingSimulationOptions& options) {
  return options.vehicle == VehicleKind::kForklift ? options.forklift.drive_lag
                                                   : options.differential_drive.wheel_lag;
}

// kNoiseModel's noise about `truth` (the pallet in the sensor frame): drawn
// along and across the pallet's axis and in heading.
Pose2d NoisyPallet(const Pose2d& truth, const DockingSimulationOptions& options, Rng* rng) {
  const double along = rng->Normal(0.0, options.localization_longitudinal_sigma);
  const double across = rng->Normal(0.0, options.localization_lateral_sigma);
  const double turn = rng->Normal(0.0, options.localization_heading_sigma);
  return Compose(truth, {along, across, turn});
}

// The noise model's answer to `request`: the pallet found where it truly is
// (plus noise) if that lies in the request's search window, as a localizer
// searching only there would; else nothing found.
LocalizeResult NoiseModelAnswer(const LocalizeRequest& request, const Pose2d& truth,
                                const DockingSimulationOptions& options, Rng* rng) {
  LocalizeResult result;
  if (request.prior) {
    const Pose2d& prior = *request.prior;
    if (std::hypot(truth.x - prior.x, truth.y - prior.y) > request.search.radius ||
        std::abs(AngleDifference(truth.theta, prior.theta)) > request.search.angle) {
      result.reason = "the pallet is outside the search window";
      return result;
    }
  }
  LocalizedPallet pallet;
  pallet.pose = NoisyPallet(truth, options, rng);
  pallet.match_ratio = 1.0;
  result.pallets.push_back(pallet);
  result.accepted = true;
  return result;
}

// The trace entry of one control cycle, and the largest true tracking error
// so far, against the session's plan (`projector`, when it has one).
void RecordCycle(double time, const Posture& truth, const DockingCommand& c,
                 const PathProjector* projector, double* truth_s, DockingSimulationResult* result) {
  DockingTrace trace;
  trace.time = time;
  trace.truth = truth;
  trace.estimate = c.estimate;
  trace.state = c.state;
  trace.estimated_lateral_error = c.lateral_error;
  trace.speed_command = c.speed;
  trace.curvature_command = c.curvature;
  if (projector != nullptr) {
    const PathProjection p = projector->Project(truth, *truth_s, 0.5);
    *truth_s = p.s;
    trace.s = p.s;
    trace.true_lateral_error = p.lateral_error;
    trace.true_heading_error = p.heading_error;
    if (std::abs(p.lateral_error) > result->max_tracking_error) {
      result->max_tracking_error = std::abs(p.lateral_error);
      result->max_tracking_error_s = p.s;
    }
  }
  result->trace.push_back(trace);
}

// One simulated docking: the vehicle and its sensors on one side, the
// session (the server's loop) on the other, exchanging odometry, scans,
// localizations and commands on the simulated clock.
class DockingRun {
 public:
  DockingRun(const Posture& start, const Pose2d& pallet, const DockingSimulationOptions& options)
      : start_(start),
        pallet_(pallet),
        options_(options),
        rng_(Rng::Derive(options.seed, 2)),
        scan_rng_(Rng::Derive(options.seed, 3)),
        localizer_(options.localizer_options) {}

  StatusOr<DockingSimulationResult> Run();

 private:
  DockingSessionParams Params() const;
  Status SetUpLidar();
  // The scan of this instant for the session: simulated from the true pose
  // for kLidar; for kNoiseModel an empty one (its answers come from the truth).
  StatusOr<LaserScan> ScanNow(double time);
  StatusOr<LocalizeResult> Answer(const SessionLocalization& job, const Pose2d& truth_at_scan);
  void Handle(const std::vector<DockingEvent>& events);

  const Posture start_;
  const Pose2d pallet_;
  const DockingSimulationOptions& options_;
  Rng rng_, scan_rng_;
  Localizer localizer_;
  std::optional<PalletModel> model_;  // the pallet's, EUR
  Scene scene_;
  ScannerSpec scanner_ = SickS3000();
  std::unique_ptr<VehicleModel> vehicle_;
  DockingSimulationResult result_;
  std::optional<PathProjector> projector_;  // of the session's plan
  double truth_s_ = 0.0;
  // A localization being "fitted": its job and answer, due at `due`.
  struct Pending {
    SessionLocalization job;
    StatusOr<LocalizeResult> answer = Status::Internal("not run");
    double due = 0.0;
  };
  std::optional<Pending> pending_;
};

DockingSessionParams DockingRun::Params() const {
  DockingSessionParams params;
  params.limits = options_.session.planner.limits;
  params.velocity = options_.session.controller.velocity;
  // The LIDAR at the control point; the prior as a truck gives it, in the
  // LIDAR frame at the start, off by the options' errors.
  const Pose2d seen = Compose(start_.pose().Inverse(), pallet_);
  params.pallet_prior = {seen.x + options_.prior_position_error, seen.y,
                         seen.theta + options_.prior_heading_error};
  if (options_.stopping_lag_from_vehicle) params.stopping_lag = VehicleLag(options_);
  return params;
}

Status DockingRun::SetUpLidar() {
  StatusOr<PalletModel> model = BuiltinModel("euro");
  if (!model.ok()) return model.status();
  model_.emplace(std::move(model).value());
  scene_.pallets.push_back({*model_, pallet_});
  return Status::Ok();
}

StatusOr<LaserScan> DockingRun::ScanNow(double time) {
  if (options_.localizer == SimulatedLocalizer::kNoiseModel) {
    LaserScan scan;
    scan.stamp = time;
    return scan;
  }
  StatusOr<LidarSimulator> lidar =
      LidarSimulator::Create(scene_, scanner_, vehicle_->truth().pose());
  if (!lidar.ok()) return lidar.status().WithContext("simulated LIDAR");
  return lidar->Scan(scan_rng_, time);
}

StatusOr<LocalizeResult> DockingRun::Answer(const SessionLocalization& job,
                                            const Pose2d& truth_at_scan) {
  if (!job.initial && !options_.relocalize) {
    LocalizeResult none;
    none.reason = "re-localization off (odometry only)";
    return none;
  }
  if (options_.localizer == SimulatedLocalizer::kLidar)
    return localizer_.Localize(job.request, *model_);
  // The pallet in the sensor frame at the scan (the LIDAR at the control point).
  return NoiseModelAnswer(job.request, Compose(truth_at_scan.Inverse(), pallet_), options_, &rng_);
}

void DockingRun::Handle(const std::vector<DockingEvent>& events) {
  for (const DockingEvent& event : events) {
    if (const auto* change = std::get_if<DockingStateChange>(&event)) {
      result_.final_state = change->state;
      result_.cause = change->cause;
      result_.reason = change->reason;
    } else if (const auto* path = std::get_if<DockingPathAnnouncement>(&event)) {
      result_.plan = path->path->path;
      projector_.emplace(result_.plan);
      truth_s_ = 0.0;
    } else if (const auto* localization = std::get_if<DockingLocalization>(&event)) {
      ++result_.localizations;
      if (!localization->initial && localization->applied) ++result_.relocalizations_applied;
    }
  }
}

StatusOr<DockingSimulationResult> DockingRun::Run() {
  StatusOr<std::unique_ptr<VehicleModel>> vehicle = MakeVehicle(start_, options_);
  if (!vehicle.ok()) return vehicle.status();
  vehicle_ = std::move(vehicle).value();
  PALLETDOCK_RETURN_IF_ERROR(SetUpLidar());
  const StatusOr<DockingGoal> true_goal = ComputeDockingGoal(pallet_, options_.session.goal);
  if (!true_goal.ok()) return true_goal.status();
  result_.goal = true_goal->entry;
  result_.final_state = DockingState::kLocalizing;

  DockingSession session(options_.session, Params());
  std::vector<DockingEvent> events;
  VehicleCommand command;
  std::uint64_t sequence = 0;
  double time = 0.0, next_control = 0.0, next_scan = 0.0;
  bool finished = false;
  while (time < options_.max_time) {
    if (pending_ && time >= pending_->due) {
      session.OnLocalized(pending_->job, pending_->answer, &events);
      pending_.reset();
    }
    if (!finished && time >= next_control) {
      session.OnOdometry(vehicle_->odometry(), time, ++sequence, std::nullopt, &events);
      Handle(events);
      for (const DockingEvent& event : events) {
        if (const auto* c = std::get_if<DockingCommand>(&event)) {
          command = {c->speed, c->curvature};
          RecordCycle(time, vehicle_->truth(), *c, projector_ ? &*projector_ : nullptr, &truth_s_,
                      &result_);
        }
      }
      events.clear();
      if (session.finished()) {
        finished = true;
        result_.duration = time;
      }
      next_control +=
          options_.control_period * (1.0 + options_.control_jitter * rng_.Uniform(-1.0, 1.0));
    }
    if (!finished && time >= next_scan) {
      StatusOr<LaserScan> scan = ScanNow(time);
      if (!scan.ok()) return scan.status();
      const Pose2d truth = vehicle_->truth().pose();
      if (std::optional<SessionLocalization> job = session.OnScan(std::move(*scan), time)) {
        StatusOr<LocalizeResult> answer = Answer(*job, truth);
        pending_ =
            Pending{std::move(*job), std::move(answer), time + options_.localization_latency};
      }
      next_scan += options_.scan_period;
    }
    Handle(events);  // the answers to localizations
    events.clear();
    vehicle_->Step(command, options_.physics_step);
    time += options_.physics_step;
    // After the last command, let the vehicle come to rest before measuring.
    if (finished && std::abs(vehicle_->speed()) < 1e-4) break;
  }
  if (!finished) {
    result_.final_state = DockingState::kAborted;
    result_.cause = DockEndCause::kTimeout;
    result_.reason = "simulation reached max_time before the docking ended";
    result_.duration = time;
  }
  const Pose2d final_error = Between(result_.goal, vehicle_->truth());
  result_.final_longitudinal_error = final_error.x;
  result_.final_lateral_error = final_error.y;
  result_.final_heading_error = final_error.theta;
  return std::move(result_);
}

}  // namespace

bool DockingSimulationOptions::IsValid(std::string* error) const {
  std::string sub;
  if (!disturbance.IsValid(&sub)) return OptionError(error, sub);
  if (!differential_drive.IsValid(&sub)) return OptionError(error, sub);
  if (!forklift.IsValid(&sub)) return OptionError(error, sub);
  if (!session.IsValid(&sub)) return OptionError(error, sub);
  if (localizer == SimulatedLocalizer::kLidar && !localizer_options.IsValid(&sub))
    return OptionError(error, "localizer." + sub);
  if (!(std::isfinite(localization_longitudinal_sigma) && localization_longitudinal_sigma >= 0.0))
    return OptionError(error, "localization_longitudinal_sigma: must be >= 0");
  if (!(std::isfinite(localization_lateral_sigma) && localization_lateral_sigma >= 0.0))
    return OptionError(error, "localization_lateral_sigma: must be >= 0");
  if (!(std::isfinite(localization_heading_sigma) && localization_heading_sigma >= 0.0))
    return OptionError(error, "localization_heading_sigma: must be >= 0");
  if (!(std::isfinite(localization_latency) && localization_latency >= 0.0 &&
        localization_latency <= 1.0))
    return OptionError(error, "localization_latency: must be in [0, 1] s");
  if (!(std::isfinite(prior_position_error) && std::abs(prior_position_error) <= 5.0))
    return OptionError(error, "prior_position_error: must be within 5 m");
  if (!(std::isfinite(prior_heading_error) && std::abs(prior_heading_error) <= 1.0))
    return OptionError(error, "prior_heading_error: must be within 1 rad");
  if (!IsPositiveFinite(physics_step)) return OptionError(error, "physics_step: must be positive");
  if (!(IsPositiveFinite(control_period) && control_period >= physics_step))
    return OptionError(error, "control_period: must be at least physics_step");
  if (!(control_jitter >= 0.0 && control_jitter < 1.0))
    return OptionError(error, "control_jitter: must be in [0, 1)");
  if (!(IsPositiveFinite(scan_period) && scan_period >= physics_step))
    return OptionError(error, "scan_period: must be at least physics_step");
  if (!IsPositiveFinite(max_time)) return OptionError(error, "max_time: must be positive");
  return true;
}

StatusOr<DockingSimulationResult> SimulateDocking(const Posture& start, const Pose2d& pallet,
                                                  const DockingSimulationOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) return Status::InvalidArgument(error);
  if (!start.IsFinite()) return Status::InvalidArgument("start: posture is not finite");
  if (!pallet.IsFinite()) return Status::InvalidArgument("pallet: pose is not finite");
  return DockingRun(start, pallet, options).Run();
}

namespace {

// The controller's options for a path of its own (no session): the
// session's, its stopping lead the vehicle's lag when the options say so.
PcSlidingOptions ControllerOptions(const DockingSimulationOptions& options) {
  PcSlidingOptions controller = options.session.controller;
  if (options.stopping_lag_from_vehicle) controller.stopping_lead_time = VehicleLag(options);
  return controller;
}

// A simulated re-localization of the vehicle at `truth`: the noise model's
// noise along and across the goal's heading (`goal_theta`), and in heading.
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
  OdometryFusion fusion(options.session.fusion);
  fusion.AddOdometry(0.0, model.odometry().pose());
  const double fix_period = options.session.near_relocalize_period;
  Posture estimate = start;
  VehicleCommand command{0.0, start.kappa};
  double time = 0.0, next_control = 0.0, next_fix = fix_period;
  double truth_s = 0.0;
  bool finished = false;
  while (time < options.max_time) {
    if (!finished && time >= next_control) {
      estimate.kappa = model.odometry().kappa;
      const ControlCommand c = controller->Update(estimate, time);
      command = {c.speed, c.curvature};
      DockingCommand as_session;
      as_session.estimate = estimate;
      as_session.state = c.state;
      as_session.lateral_error = c.lateral_error;
      as_session.speed = c.speed;
      as_session.curvature = c.curvature;
      RecordCycle(time, model.truth(), as_session, &truth_projector, &truth_s, &result);
      if (IsFinal(c.state)) {
        finished = true;
        result.final_state = c.state;
        result.cause = c.cause;
        result.reason = c.reason;
        result.duration = time;
      }
      next_control +=
          options.control_period * (1.0 + options.control_jitter * rng.Uniform(-1.0, 1.0));
    }
    model.Step(command, options.physics_step);
    time += options.physics_step;
    fusion.AddOdometry(time, model.odometry().pose());
    if (options.relocalize && fix_period > 0.0 && time >= next_fix) {
      next_fix += fix_period;
      if (fusion.ApplyFix(time, NoisyFix(model.truth(), result.goal.theta, options, &rng))
              .applied())
        ++result.relocalizations_applied;
    }
    const Pose2d fused = fusion.Estimate();
    estimate = {fused.x, fused.y, fused.theta, model.odometry().kappa};
    if (finished && std::abs(model.speed()) < 1e-4) break;
  }
  if (!finished) {
    result.final_state = DockingState::kAborted;
    result.cause = DockEndCause::kTimeout;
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
