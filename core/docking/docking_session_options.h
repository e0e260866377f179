#ifndef PALLETDOCK_CORE_DOCKING_DOCKING_SESSION_OPTIONS_H_
#define PALLETDOCK_CORE_DOCKING_DOCKING_SESSION_OPTIONS_H_

#include <string>

#include "core/common/option_range.h"
#include "core/docking/odometry_fusion.h"
#include "core/planning/docking_goal.h"
#include "core/planning/path_solver.h"
#include "core/planning/pc_sliding_controller.h"

namespace palletdock {

// How one docking localizes, plans and controls: a Dock stream's session and
// the in-process simulation of one (core/sim/docking_simulation) alike. The
// stream's transport (resume grace, idle timeout) is the server's.
struct DockingSessionOptions {
  // Scans (from the standing truck) averaged for the first localization.
  int initial_scans = 5;
  static constexpr OptionRange kInitialScansRange = OptionRange::In(1, 100);
  // Attempts of the first localization, each on fresh scans, before aborting.
  int max_localize_attempts = 3;
  static constexpr OptionRange kMaxLocalizeAttemptsRange = OptionRange::In(1, 1000);
  // While approaching, one scan is re-localized at most this often (seconds
  // of the truck's clock); scans in between are counted but not fitted, since
  // the fit costs far more than a scan period and 50 trucks share the cores.
  double relocalize_period = 0.5;
  static constexpr OptionRange kRelocalizePeriodRange = OptionRange::AtLeast(0, "s");
  // The same once at most near_distance of the path is left: the last
  // metres decide the millimetres, and the filter needs many fixes there to
  // average their noise and to have the lateral error right before the
  // straight final approach, which leaves no room to correct it without a
  // heading error at the end (one fit takes about 10 ms, so this costs about
  // 0.1 core per truck for the few seconds of the approach).
  double near_relocalize_period = 0.1;
  static constexpr OptionRange kNearRelocalizePeriodRange = OptionRange::AtLeast(0, "s");
  double near_distance = 1.5;  // m of path left
  static constexpr OptionRange kNearDistanceRange = OptionRange::AtLeast(0, "m");
  // Within near_distance the truck drives on odometry alone at most as far
  // as its velocity profile takes it in this time: once the travel since the
  // scan of the last applied fix passes half of that, the speed falls
  // linearly, to controller.min_speed at the whole, until the next fix is
  // applied. A server short of CPU (its work queue full, fits refused or
  // late) so docks its trucks slower, not worse; at the full fix rate (one
  // per near_relocalize_period, tens of milliseconds late) it never acts.
  double near_max_fix_age = 0.2;  // s
  // How re-localizations correct the odometry (the one filter of the
  // session and the simulation; its defaults are the session's): each fix
  // moves the estimate only part of the way (0.3 of the position error,
  // 0.25 of the heading error), since re-localizations are few and noisy and
  // odometry drifts slowly; a fix more than 0.15 m or 0.15 rad from the
  // prediction is taken as a wrong match and ignored. Config keys
  // docking.fix_gain, heading_fix_gain and drift_gain, with the ranges
  // declared in OdometryFusionOptions.
  OdometryFusionOptions fusion;
  DockingGoalOptions goal;
  PathSolverOptions planner;
  PcSlidingOptions controller;
  // The drive lag the controller plans with (controller.stopping_lead_time;
  // config key docking.stopping_lag, and a Dock start's
  // vehicle.stopping_lag): a docking allows at most 2 s, where the
  // controller itself takes any lag.
  static constexpr OptionRange kStoppingLagRange = OptionRange::In(0, 2, "s");

  bool IsValid(std::string* error) const;
};

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_DOCKING_DOCKING_SESSION_OPTIONS_H_
