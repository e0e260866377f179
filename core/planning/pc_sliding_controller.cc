#include "core/planning/pc_sliding_controller.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

#include "core/common/option_checks.h"
#include "core/common/option_range.h"

namespace palletdock {
namespace {

// `p` moved `offset` to its left (negative: right), heading unchanged.
Posture ShiftedLeft(Posture p, double offset) {
  p.x -= std::sin(p.theta) * offset;
  p.y += std::cos(p.theta) * offset;
  return p;
}

std::string Format(const char* format, double a, double b) {
  char buffer[160];
  std::snprintf(buffer, sizeof(buffer), format, a, b);
  return buffer;
}

}  // namespace

bool PcSlidingOptions::IsValid(std::string* error) const {
  if (!CheckOptionRange("controller.lookahead", lookahead, kLookaheadRange, error)) return false;
  using R = OptionRange;
  if (!CheckOptionRange("controller.final_approach_distance", final_approach_distance,
                        R::AtLeast(0, "m"), error) ||
      !CheckOptionRange("controller.command_horizon", command_horizon, R::AtLeast(0, "s"), error) ||
      !CheckOptionRange("controller.min_speed", min_speed, R::Above(0, "m/s"), error) ||
      !CheckOptionRange("controller.dock_tolerance", dock_tolerance, R::Above(0, "m"), error) ||
      // Any lag here; a docking allows at most DockingSessionOptions::kStoppingLagRange.
      !CheckOptionRange("controller.stopping_lead_time", stopping_lead_time, R::AtLeast(0, "s"),
                        error) ||
      !CheckOptionRange("controller.max_lateral_error", max_lateral_error, R::Above(0, "m"),
                        error) ||
      !CheckOptionRange("controller.max_heading_error", max_heading_error, R::Above(0, "rad"),
                        error) ||
      !CheckOptionRange("controller.timeout", timeout, R::Above(0, "s"), error) ||
      !CheckOptionRange("controller.max_consecutive_replan_failures",
                        max_consecutive_replan_failures, R::AtLeast(0), error) ||
      !CheckOptionRange("controller.projection_window", projection_window, R::Above(0, "m"), error))
    return false;
  std::string sub;
  if (!replan.IsValid(&sub)) return OptionError(error, "controller.replan." + sub);
  if (!velocity.IsValid(&sub)) return OptionError(error, "controller." + sub);
  if (lookahead < 2.0 * replan.min_distance)
    return OptionError(error, "controller.lookahead: must be at least twice replan.min_distance");
  return true;
}

StatusOr<PcSlidingController> PcSlidingController::Create(const Path& reference,
                                                          const PcSlidingOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) return Status::InvalidArgument(error);
  if (reference.empty() || !(reference.Length() > 0.0))
    return Status::InvalidArgument("reference: empty path");
  StatusOr<VelocityProfile> profile = VelocityProfile::Compute(reference, options.velocity);
  if (!profile.ok()) return profile.status();
  return PcSlidingController(reference, options, std::move(*profile));
}

PcSlidingController::PcSlidingController(const Path& reference, const PcSlidingOptions& options,
                                         VelocityProfile profile)
    : options_(options),
      projector_(reference),
      solver_(options.replan),
      profile_(std::move(profile)) {}

ControlCommand PcSlidingController::Finish(DockingState state, DockEndCause cause,
                                           std::string reason, ControlCommand command) {
  state_ = state;
  final_cause_ = cause;
  final_reason_ = std::move(reason);
  command.state = state_;
  command.cause = final_cause_;
  command.reason = final_reason_;
  command.speed = 0.0;
  return command;
}

ControlCommand PcSlidingController::Update(const Posture& estimate, double time) {
  ControlCommand command;
  if (state_ == DockingState::kDocked || state_ == DockingState::kAborted) {
    command.state = state_;
    command.cause = final_cause_;
    command.reason = final_reason_;
    command.curvature = std::isfinite(estimate.kappa) ? estimate.kappa : 0.0;
    command.s = last_s_;
    command.remaining = reference().Length() - last_s_;
    return command;
  }
  if (!estimate.IsFinite() || !std::isfinite(time))
    return Finish(DockingState::kAborted, DockEndCause::kInvalidEstimate,
                  "estimate or time is not finite", command);
  if (!started_) {
    started_ = true;
    start_time_ = time;
    last_time_ = time;
  }
  ModelDrive(time);
  const PathProjection projection =
      projector_.Project(estimate, last_s_, options_.projection_window);
  last_s_ = projection.s;
  command.s = projection.s;
  command.lateral_error = projection.lateral_error;
  command.heading_error = projection.heading_error;
  command.remaining = reference().Length() - projection.s;
  command.curvature = estimate.kappa;

  DockEndCause failure_cause = DockEndCause::kNone;
  if (std::string failure = TrackingFailure(projection, time, &failure_cause); !failure.empty())
    return Finish(DockingState::kAborted, failure_cause, std::move(failure), command);
  const double roll = modelled_speed_ * options_.stopping_lead_time;
  if (command.remaining <=
      std::max(options_.dock_tolerance, roll + 0.5 * modelled_speed_ * cycle_period_))
    return Finish(DockingState::kDocked, DockEndCause::kDocked, "reached the goal", command);
  state_ = command.remaining <= options_.final_approach_distance ? DockingState::kFinalApproach
                                                                 : DockingState::kFollowing;
  command.state = state_;
  command.speed =
      std::max(options_.min_speed, std::min(speed_limit_, profile_.SpeedAt(projection.s)));
  last_speed_command_ = command.speed;
  return Replan(estimate, projection, command);
}

void PcSlidingController::ModelDrive(double time) {
  const double elapsed = time - last_time_;
  last_time_ = time;
  if (elapsed <= 0.0) return;
  modelled_speed_ = options_.stopping_lead_time > 0.0
                        ? last_speed_command_ + (modelled_speed_ - last_speed_command_) *
                                                    std::exp(-elapsed / options_.stopping_lead_time)
                        : last_speed_command_;
  cycle_period_ = cycle_period_ == 0.0 ? elapsed : 0.9 * cycle_period_ + 0.1 * elapsed;
}

std::string PcSlidingController::TrackingFailure(const PathProjection& projection, double time,
                                                 DockEndCause* cause) const {
  *cause = DockEndCause::kTimeout;
  if (time - start_time_ > options_.timeout)
    return Format("timeout: not docked after %.1f s (controller.timeout %.1f s)",
                  time - start_time_, options_.timeout);
  *cause = DockEndCause::kTrackingError;
  if (std::abs(projection.lateral_error) > options_.max_lateral_error)
    return Format("tracking error: lateral %.3f m exceeds max_lateral_error %.3f m",
                  projection.lateral_error, options_.max_lateral_error);
  if (std::abs(projection.heading_error) > options_.max_heading_error)
    return Format("tracking error: heading %.3f rad exceeds max_heading_error %.3f rad",
                  projection.heading_error, options_.max_heading_error);
  *cause = DockEndCause::kNone;
  return "";
}

ControlCommand PcSlidingController::Replan(const Posture& estimate,
                                           const PathProjection& projection,
                                           ControlCommand command) {
  // Re-plan from the estimate to the reference posture a lookahead ahead
  // (past the end, on the path's extension: the target keeps sliding while
  // the vehicle closes in). The estimate's curvature is clamped to the
  // limits so that a noisy curvature reading cannot make it unplannable.
  Posture from = estimate;
  const double max_kappa = options_.replan.limits.max_curvature;
  from.kappa = std::clamp(from.kappa, -max_kappa, max_kappa);
  // Within the last lookahead of the path the re-plan removes only the share
  // remaining / lookahead of the lateral error, none at the end: it aims at
  // the reference shifted towards the vehicle by the rest. A lateral error
  // is removed over about a lookahead by turning towards the path (about
  // 1.5 lateral / lookahead rad); a correction begun with less than that
  // left is cut off by the stop, the truck still turned. A fix applied in
  // the last centimetres (sparse when the server is short of CPU) moves
  // the estimate by a millimetre or two, which the lateral bar allows and
  // which, steered out, left the truck 0.3-0.5 deg off at the stop; aligned
  // with the path instead, the heading ends right and the lateral error
  // stays what it was.
  const double remaining = reference().Length() - projection.s;
  const double lateral_kept =
      (1.0 - std::clamp(remaining / options_.lookahead, 0.0, 1.0)) * projection.lateral_error;
  // A deviation too large to remove within one lookahead (the vehicle put
  // down off the path, a late fix) is aimed further ahead instead: twice,
  // then four times as far, before the cycle counts as a failed re-plan.
  StatusOr<Path> replan = Status::Internal("no re-plan tried");
  for (double stretch : {1.0, 2.0, 4.0}) {
    const Posture target = ShiftedLeft(
        projector_.PostureAt(projection.s + stretch * options_.lookahead), lateral_kept);
    replan = last_replan_.empty() || stretch > 1.0
                 ? solver_.Solve(from, target)
                 : solver_.Solve(from, target, last_replan_.segments().front());
    if (replan.ok()) break;
  }
  if (replan.ok()) {
    replan_failures_ = 0;
    last_replan_ = std::move(*replan);
    const double ahead = std::min(command.speed * options_.command_horizon, last_replan_.Length());
    command.curvature = last_replan_.CurvatureAt(ahead);
    return command;
  }
  if (++replan_failures_ > options_.max_consecutive_replan_failures)
    return Finish(DockingState::kAborted, DockEndCause::kReplanFailed,
                  "infeasible re-plan " + std::to_string(replan_failures_) +
                      " cycles in a row: " + replan.status().message(),
                  command);
  command.curvature = reference().CurvatureAt(projection.s);
  return command;
}

}  // namespace palletdock
