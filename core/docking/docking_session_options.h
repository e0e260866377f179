#ifndef PALLETDOCK_CORE_DOCKING_DOCKING_SESSION_OPTIONS_H_
#define PALLETDOCK_CORE_DOCKING_DOCKING_SESSION_OPTIONS_H_

#include <string>

#include "core/planning/docking_goal.h"
#include "core/planning/path_solver.h"
#include "core/planning/pc_sliding_controller.h"

namespace palletdock {

// How one truck's Dock stream localizes, plans and controls.
struct DockingSessionOptions {
  // Scans (from the standing truck) averaged for the first localization.
  int initial_scans = 5;
  // Attempts of the first localization, each on fresh scans, before aborting.
  int max_localize_attempts = 3;
  // While approaching, one scan is re-localized at most this often (seconds
  // of the truck's clock); scans in between are counted but not fitted, since
  // the fit costs far more than a scan period and 50 trucks share the cores.
  double relocalize_period = 0.5;
  // The same once at most near_distance of the path is left: the last
  // metres decide the millimetres, and the filter needs many fixes there to
  // average their noise and to have the lateral error right before the
  // straight final approach, which leaves no room to correct it without a
  // heading error at the end (one fit takes about 10 ms, so this costs about
  // 0.1 core per truck for the few seconds of the approach).
  double near_relocalize_period = 0.1;
  double near_distance = 1.5;  // m of path left
  // Within near_distance the truck drives on odometry alone at most as far
  // as its velocity profile takes it in this time: once the travel since the
  // scan of the last applied fix passes half of that, the speed falls
  // linearly, to controller.min_speed at the whole, until the next fix is
  // applied. A server short of CPU (its work queue full, fits refused or
  // late) so docks its trucks slower, not worse; at the full fix rate (one
  // per near_relocalize_period, tens of milliseconds late) it never acts.
  double near_max_fix_age = 0.2;  // s
  // Share of a re-localization in the correction of the odometry's position
  // and heading (a constant-gain complementary filter, as the docking
  // simulation fuses its fixes): re-localizations are few and noisy, odometry
  // drifts slowly, so each fix moves the estimate only part of the way.
  double fix_gain = 0.3;
  double heading_fix_gain = 0.25;
  // Share of a re-localization's heading innovation in the estimated rate
  // at which the odometry's heading drifts (an alpha-beta filter, as the
  // docking simulation's; 0 turns the rate off).
  double drift_gain = 0.0;
  // A re-localization whose pose differs from the prediction by more than
  // these is taken as a wrong match and ignored.
  double max_fix_position_jump = 0.15;  // m
  double max_fix_heading_jump = 0.15;   // rad
  // A session whose stream broke (network, or the call cancelled) is kept
  // this long for the truck to resume it (seconds).
  double resume_grace = 15.0;
  // A stream from which nothing arrived, or whose answer could not be
  // written, for this long is cancelled and its session aborted and freed
  // (seconds): a stalled or non-reading truck holds nothing for longer.
  double idle_timeout = 10.0;
  DockingGoalOptions goal;
  PathSolverOptions planner;
  PcSlidingOptions controller;

  bool IsValid(std::string* error) const;
};

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_DOCKING_DOCKING_SESSION_OPTIONS_H_
