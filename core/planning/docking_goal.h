#ifndef PALLETDOCK_CORE_PLANNING_DOCKING_GOAL_H_
#define PALLETDOCK_CORE_PLANNING_DOCKING_GOAL_H_

#include <string>

#include "core/common/option_range.h"
#include "core/common/status.h"
#include "core/geometry/pose2d.h"
#include "core/planning/path.h"
#include "core/planning/path_solver.h"
#include "core/planning/posture.h"

namespace palletdock {

// Where the vehicle's control point (the origin of the frame the plan is in,
// e.g. the LIDAR's) must end to enter a pallet, and how it approaches.
struct DockingGoalOptions {
  // Distance from the pallet's front face back along the pallet's x axis to
  // the final posture (docs/formats.md's pallet frame: x goes into the pallet).
  // Set it to the control point's distance behind the fork tips to have the
  // tips at the face, or less to end with the forks inside.
  double standoff = 0.3;  // m
  static constexpr OptionRange kStandoffRange = OptionRange::Any("m");
  // The path ends with this much straight line on the pallet axis, so the
  // forks travel parallel to the pallet's stringers while entering and the
  // controller has room to remove the last lateral error.
  double final_approach_length = 0.8;  // m
  static constexpr OptionRange kFinalApproachLengthRange = OptionRange::AtLeast(0, "m");

  bool IsValid(std::string* error) const;
};

struct DockingGoal {
  // Final posture: on the pallet's x axis, `standoff` before its face,
  // heading along the axis, kappa = 0.
  Posture entry;
  // Start of the straight final approach (entry moved back along the axis).
  Posture approach_start;
  double final_approach_length = 0.0;
};

// The docking goal of a pallet whose pose is given in the planning frame.
StatusOr<DockingGoal> ComputeDockingGoal(const Pose2d& pallet, const DockingGoalOptions& options);

// A path from `start` to `goal.entry`: the solver's path to approach_start
// followed by the straight final approach. Errors as PathSolver::Solve.
StatusOr<Path> PlanDockingPath(const PathSolver& solver, const Posture& start,
                               const DockingGoal& goal);

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_PLANNING_DOCKING_GOAL_H_
