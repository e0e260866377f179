#ifndef PALLETDOCK_CORE_SIM_DOCKING_SIMULATION_H_
#define PALLETDOCK_CORE_SIM_DOCKING_SIMULATION_H_

#include <cstdint>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/geometry/pose2d.h"
#include "core/planning/docking_goal.h"
#include "core/planning/path.h"
#include "core/planning/path_solver.h"
#include "core/planning/pc_sliding_controller.h"
#include "core/sim/differential_drive_model.h"
#include "core/sim/tricycle_forklift_model.h"

namespace palletdock {

enum class VehicleKind { kForklift, kDifferentialDrive };

// Closed-loop docking in simulation: plan to the pallet, then PC-Sliding on
// the posture estimate while a vehicle model drives.
//
// The estimate is odometry corrected by periodic absolute fixes of the
// vehicle relative to the pallet (what re-localising the pallet in each new
// LIDAR scan gives during the approach), fused by a constant-gain
// complementary filter (alpha-beta for the heading). Dead reckoning alone cannot dock to a
// centimetre: wheels slipping differently by 2 % bend the driven path by about a degree per metre
// and the encoders never see it. Set localization_period to 0 to run on odometry only.
struct DockingSimulationOptions {
  VehicleKind vehicle = VehicleKind::kForklift;
  VehicleDisturbanceOptions disturbance;  // replaces the vehicle options' own
  DifferentialDriveOptions differential_drive;
  TricycleForkliftOptions forklift;

  // Fix noise is drawn in the pallet frame with the standard uncertainties
  // the paper measured for its pallet localisation (its uncertainty evaluation): 5 mm along the
  // pallet axis, 1 mm across it, 0.4 deg in heading.
  double localization_period = 0.1;                // s; 0 disables the fixes
  double localization_longitudinal_sigma = 0.005;  // m
  double localization_lateral_sigma = 0.001;       // m
  double localization_heading_sigma = 0.007;       // rad
  // Share of each fix in the estimate's position.
  double localization_gain = 0.3;
  // Heading is fused by an alpha-beta filter: the fix's share in the heading
  // and in an estimated odometry heading drift rate. Wheels slipping
  // differently make the odometry heading drift steadily (a constant rate),
  // which a plain blend would leave as a bias; a low alpha averages the
  // 0.4 deg fix noise.
  double localization_heading_gain = 0.15;
  double localization_drift_gain = 0.01;

  double physics_step = 0.005;  // s
  // Control cycles come every control_period, each one randomly up to
  // control_jitter of it early or late: the controller must not rely on a
  // fixed rate.
  double control_period = 0.05;  // s
  double control_jitter = 0.2;
  double max_time = 180.0;  // s of simulated time
  std::uint64_t seed = 1;

  DockingGoalOptions docking;
  PathSolverOptions planner;
  PcSlidingOptions controller;
  // Time the stop by the simulated vehicle's own drive lag (forklift
  // drive_lag, differential drive wheel_lag), as a truck declares it in its
  // Dock start, instead of controller.stopping_lead_time.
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
  Path plan;
  // The posture the run must end in: the docking goal's entry posture, or
  // the end of a given path.
  Posture goal;
  DockingState final_state = DockingState::kFollowing;
  std::string reason;
  // True final posture relative to `goal`, in its frame: x along its
  // heading (positive past the goal), y left of it.
  double final_longitudinal_error = 0.0;  // m
  double final_lateral_error = 0.0;       // m
  double final_heading_error = 0.0;       // rad
  // Largest |true lateral following error| over the run, and where.
  double max_tracking_error = 0.0;
  double max_tracking_error_s = 0.0;
  double duration = 0.0;  // s until docked (or aborted)
  std::vector<DockingTrace> trace;
};

// Runs one docking from the true start posture to the pallet (both in one
// world frame). Errors: InvalidArgument for bad input or options; the plan's
// infeasibility as PathSolver reports it. A run that aborts is a result, not
// an error.
StatusOr<DockingSimulationResult> SimulateDocking(const Posture& start, const Pose2d& pallet,
                                                  const DockingSimulationOptions& options);

// Runs the controller along a given reference path (the vehicle starts at
// its start) to its end posture; the fixes' noise frame is the end heading.
// Errors: InvalidArgument for bad options or an empty path.
StatusOr<DockingSimulationResult> SimulatePathFollowing(const Path& plan,
                                                        const DockingSimulationOptions& options);

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_SIM_DOCKING_SIMULATION_H_
