#ifndef PALLETDOCK_CORE_SIM_DOCKING_SIMULATION_H_
#define PALLETDOCK_CORE_SIM_DOCKING_SIMULATION_H_

#include <cstdint>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/docking/docking_session_options.h"
#include "core/geometry/pose2d.h"
#include "core/localize/localizer_options.h"
#include "core/planning/docking_state.h"
#include "core/planning/path.h"
#include "core/sim/differential_drive_model.h"
#include "core/sim/tricycle_forklift_model.h"

namespace palletdock {

enum class VehicleKind { kForklift, kDifferentialDrive };

// What answers the docking session's localizations in a simulation.
enum class SimulatedLocalizer {
  // The pallet where it truly is in the sensor frame at the scan, plus noise
  // drawn in the pallet frame with the standard uncertainties the paper
  // measured for its pallet localization: fast, for thousands of runs.
  kNoiseModel,
  // The LIDAR simulator's scans of the pallet from the true pose, fitted by
  // the real Localizer, as the server does.
  kLidar,
};

// A docking in simulation through the one docking loop: DockingSession (the
// server's, with its options) is fed the odometry of a simulated vehicle and
// the scans of its LIDAR, its localizations are answered by a simulated
// localizer, and its commands drive the vehicle. Dead reckoning alone cannot
// dock to a centimetre: wheels slipping differently by 2 % bend the driven
// path by about a degree per metre and the encoders never see it; the
// session's re-localizations correct it.
struct DockingSimulationOptions {
  VehicleKind vehicle = VehicleKind::kForklift;
  VehicleDisturbanceOptions disturbance;  // replaces the vehicle options' own
  DifferentialDriveOptions differential_drive;
  TricycleForkliftOptions forklift;

  // The docking: the server's session options and defaults (fusion, goal,
  // planner, controller, re-localization periods).
  DockingSessionOptions session;
  // Re-localize while driving (the session's periods); false: the first fit
  // only, then odometry alone.
  bool relocalize = true;

  SimulatedLocalizer localizer = SimulatedLocalizer::kNoiseModel;
  // kNoiseModel's noise, in the pallet frame: 5 mm along its axis, 1 mm
  // across it, 0.4 deg in heading.
  double localization_longitudinal_sigma = 0.005;  // m
  double localization_lateral_sigma = 0.001;       // m
  double localization_heading_sigma = 0.007;       // rad
  // kLidar's localizer.
  LocalizerOptions localizer_options;
  // From a scan to its localization's answer (the fit and the work queue),
  // s: the session applies each fix at its scan's stamp meanwhile.
  double localization_latency = 0.01;

  // The prior of the start message: the true pallet moved this much along
  // the truck's x and turned (the session searches its default window).
  double prior_position_error = 0.10;  // m
  double prior_heading_error = 0.05;   // rad

  double physics_step = 0.005;  // s
  // Odometry updates (each answered by one command) come every
  // control_period, each one randomly up to control_jitter of it early or
  // late: the controller must not rely on a fixed rate.
  double control_period = 0.02;  // s (50 Hz, as the simulated truck's)
  double control_jitter = 0.2;
  double scan_period = 0.04;  // s (25 Hz)
  double max_time = 180.0;    // s of simulated time
  std::uint64_t seed = 1;
  // Time the stop by the simulated vehicle's own drive lag (forklift
  // drive_lag, differential drive wheel_lag), as a truck declares it in its
  // Dock start, instead of session.controller.stopping_lead_time.
  bool stopping_lag_from_vehicle = true;

  bool IsValid(std::string* error) const;
};

// One control cycle of a run.
struct DockingTrace {
  double time = 0.0;
  Posture truth;
  Posture estimate;
  DockingState state = DockingState::kFollowing;
  double s = 0.0;                   // true position projected on the plan
  double true_lateral_error = 0.0;  // truth's following error (Fig. 12)
  double true_heading_error = 0.0;
  double estimated_lateral_error = 0.0;  // what the controller saw
  double speed_command = 0.0;
  double curvature_command = 0.0;
};

struct DockingSimulationResult {
  // The session's plan (its odometry frame, which starts at the true start:
  // the world frame but for the odometry's drift). Empty when it planned none.
  Path plan;
  // The posture the run must end in: the entry posture of the true pallet's
  // docking goal, or the end of a given path.
  Posture goal;
  DockingState final_state = DockingState::kFollowing;
  DockEndCause cause = DockEndCause::kNone;
  std::string reason;
  // True final posture relative to `goal`, in its frame: x along its
  // heading (positive past the goal), y left of it; measured at rest.
  double final_longitudinal_error = 0.0;  // m
  double final_lateral_error = 0.0;       // m
  double final_heading_error = 0.0;       // rad
  // Largest |true lateral following error| over the run, and where.
  double max_tracking_error = 0.0;
  double max_tracking_error_s = 0.0;
  double duration = 0.0;  // s until docked (or aborted)
  int localizations = 0;  // the session's, initial ones included
  int relocalizations_applied = 0;
  std::vector<DockingTrace> trace;
};

// Runs one docking of the vehicle from the true `start` to the `pallet`
// (both in one world frame) through DockingSession. Errors: InvalidArgument
// for bad input or options. A run that aborts (no path, pallet not found,
// the controller's limits) is a result with its cause, not an error.
StatusOr<DockingSimulationResult> SimulateDocking(const Posture& start, const Pose2d& pallet,
                                                  const DockingSimulationOptions& options);

// The PC-Sliding controller alone along a given reference path (the vehicle
// starts at its start) to its end posture, for the paper's Fig. 11 and 12 on
// any path: no docking goal, so no session; the estimate is odometry fused
// (the session's filter and options) with kNoiseModel fixes every
// session.near_relocalize_period (none with relocalize false). Errors:
// InvalidArgument for bad options or an empty path.
StatusOr<DockingSimulationResult> SimulatePathFollowing(const Path& plan,
                                                        const DockingSimulationOptions& options);

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_SIM_DOCKING_SIMULATION_H_
