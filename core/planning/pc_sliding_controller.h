#ifndef PALLETDOCK_CORE_PLANNING_PC_SLIDING_CONTROLLER_H_
#define PALLETDOCK_CORE_PLANNING_PC_SLIDING_CONTROLLER_H_

#include <cmath>
#include <string>

#include "core/common/option_range.h"
#include "core/common/status.h"
#include "core/planning/docking_state.h"
#include "core/planning/path.h"
#include "core/planning/path_projector.h"
#include "core/planning/path_solver.h"
#include "core/planning/posture.h"
#include "core/planning/velocity_profile.h"

namespace palletdock {

// Re-plans correct deviations the reference path never had, starting from
// whatever curvature the (lagging) steering has now, so they get the
// vehicle's hard limits, looser than the margins a reference plan keeps.
// A steep re-plan is harmless: it is driven for one cycle only and the
// steering's own rate limit smooths it.
inline PathSolverOptions DefaultReplanOptions() {
  PathSolverOptions options;
  options.limits.max_curvature = 4.0;
  options.limits.max_curvature_rate = 40.0;
  return options;
}

struct PcSlidingOptions {
  // How far ahead of the projection on the reference path each re-plan aims.
  // A re-plan removes a deviation over about this distance, so it must fit
  // the straight final approach (0.8 m by default) with room to settle;
  // shorter makes the command follow the estimate's noise (heading noise
  // ~ lateral noise / lookahead). 0.45 m docked best over the seeded
  // closed-loop runs of both vehicle models (0.35 to 0.6 m all work).
  double lookahead = 0.45;  // m
  static constexpr OptionRange kLookaheadRange = OptionRange::Above(0, "m");
  // Remaining arc length at which the state becomes final approach (the
  // docking goal's straight approach by default).
  double final_approach_distance = 0.8;  // m
  // The commanded curvature is the re-planned path's curvature this many
  // seconds of travel ahead of its start: its start curvature is the
  // vehicle's own (that is what makes the re-plan continuous), so a command
  // must look along it by about one cycle plus the actuators' lag, or the
  // lagging steering never catches up (0.12 s left the forklift behind on
  // sharp curvature changes; 0.4 s cuts corners).
  double command_horizon = 0.25;  // s
  // Speed never drops below this before docking, so that a profile going to
  // zero at the goal still gets there.
  double min_speed = 0.03;  // m/s
  // Docked once the projection is within this of the end (or past it), or,
  // while moving, once the distance the vehicle still rolls after a zero
  // speed command brings it nearer the end now than it would a cycle later:
  // the drive follows the speed commands as a first-order lag of
  // stopping_lead_time (its speed is modelled from the commands, not
  // differentiated from the noisy estimate), and a lagging drive stopped
  // from speed v rolls v times its lag. The cycle is the mean interval
  // between the updates, so the stop is timed to half a cycle either way.
  double dock_tolerance = 0.002;    // m
  double stopping_lead_time = 0.1;  // s
  // Aborts when the following error exceeds these.
  double max_lateral_error = 0.3;  // m
  double max_heading_error = 0.6;  // rad
  // Aborts when docking takes longer than this (seconds of the caller's clock).
  double timeout = 120.0;  // s
  // Aborts after this many re-plans in a row fail (each failed cycle steers by
  // the reference path's own curvature instead).
  int max_consecutive_replan_failures = 3;
  // Projection searches this far either side of the previous projection.
  double projection_window = 0.5;  // m
  PathSolverOptions replan = DefaultReplanOptions();
  VelocityProfileOptions velocity;

  bool IsValid(std::string* error) const;
};

// What to do until the next cycle.
// The controller's states are following, final approach (within
// final_approach_distance of the goal), docked (commands are zero from then
// on) and aborted (stopped for `cause`, said in `reason`).
struct ControlCommand {
  DockingState state = DockingState::kFollowing;
  // Set once docked or aborted.
  DockEndCause cause = DockEndCause::kNone;
  double curvature = 0.0;  // 1/m
  double speed = 0.0;      // m/s
  // Following errors of the estimate the cycle was given.
  double s = 0.0;  // projection on the reference path
  double lateral_error = 0.0;
  double heading_error = 0.0;
  double remaining = 0.0;  // reference length minus s
  // Why the controller docked or aborted; empty while driving.
  std::string reason;
};

// PC-Sliding closed-loop control (Fig. 10 of the paper; De Cecco et al. 2007):
// each cycle projects the posture estimate onto the reference path, slides
// forward by the lookahead, re-plans the short polynomial-curvature path from
// the estimate (its curvature included) to the reference posture there, and
// commands the start of that re-plan. Cycles need not be periodic: each one
// only uses the estimate and the clock it is given.
class PcSlidingController {
 public:
  // Errors: InvalidArgument for options or an empty reference.
  static StatusOr<PcSlidingController> Create(const Path& reference,
                                              const PcSlidingOptions& options);

  // One control cycle; `time` is seconds on any monotonic clock. After docking
  // or aborting, every call returns the same final state with zero speed.
  ControlCommand Update(const Posture& estimate, double time);

  // Caps the speed of the following updates (never below min_speed; infinity
  // lifts it): the docking session slows a truck whose position fixes are
  // late. The cap goes through the drive model, so the stop stays timed.
  void set_speed_limit(double speed) { speed_limit_ = speed; }

  DockingState state() const { return state_; }
  const Path& reference() const { return projector_.path(); }
  const VelocityProfile& velocity_profile() const { return profile_; }
  // The latest short re-planned path (empty before the first cycle).
  const Path& last_replan() const { return last_replan_; }

 private:
  PcSlidingController(const Path& reference, const PcSlidingOptions& options,
                      VelocityProfile profile);
  ControlCommand Finish(DockingState state, DockEndCause cause, std::string reason,
                        ControlCommand command);
  // Update's steps: the drive's modelled speed since the last update (the
  // last command through its lag); the abort reason when the tracking
  // limits or the timeout are exceeded (empty otherwise); and the command's
  // curvature from a re-plan to the posture a lookahead ahead.
  void ModelDrive(double time);
  std::string TrackingFailure(const PathProjection& projection, double time,
                              DockEndCause* cause) const;
  ControlCommand Replan(const Posture& estimate, const PathProjection& projection,
                        ControlCommand command);

  PcSlidingOptions options_;
  PathProjector projector_;
  PathSolver solver_;
  VelocityProfile profile_;
  DockingState state_ = DockingState::kFollowing;
  std::string final_reason_;
  DockEndCause final_cause_ = DockEndCause::kNone;
  bool started_ = false;
  double start_time_ = 0.0;
  double last_s_ = 0.0;
  int replan_failures_ = 0;
  Path last_replan_;
  double last_speed_command_ = 0.0;
  // The drive's speed as the first-order lag of the commands gives it.
  double modelled_speed_ = 0.0;
  double last_time_ = 0.0;
  double cycle_period_ = 0.0;  // mean interval between updates (0: unknown)
  double speed_limit_ = HUGE_VAL;
};

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_PLANNING_PC_SLIDING_CONTROLLER_H_
