#include "core/planning/docking_goal.h"

#include <cmath>

#include "core/common/option_range.h"

namespace palletdock {

bool DockingGoalOptions::IsValid(std::string* error) const {
  return CheckOptionRange("docking.standoff", standoff, kStandoffRange, error) &&
         CheckOptionRange("docking.final_approach_length", final_approach_length,
                          kFinalApproachLengthRange, error);
}

StatusOr<DockingGoal> ComputeDockingGoal(const Pose2d& pallet, const DockingGoalOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) return Status::InvalidArgument(error);
  if (!pallet.IsFinite()) return Status::InvalidArgument("pallet: pose is not finite");
  DockingGoal goal;
  const double c = std::cos(pallet.theta), s = std::sin(pallet.theta);
  goal.entry = {pallet.x - options.standoff * c, pallet.y - options.standoff * s, pallet.theta,
                0.0};
  const double back = options.standoff + options.final_approach_length;
  goal.approach_start = {pallet.x - back * c, pallet.y - back * s, pallet.theta, 0.0};
  goal.final_approach_length = options.final_approach_length;
  return goal;
}

StatusOr<Path> PlanDockingPath(const PathSolver& solver, const Posture& start,
                               const DockingGoal& goal) {
  if (!(goal.final_approach_length > 0.0)) return solver.Solve(start, goal.entry);
  // A truck that starts close to the pallet (a docking restarted where the
  // truck stood when its server died), or standing on a curve with its
  // steering turned, may have too little room to unwind its curvature before
  // the full straight: the cubic to the approach start then needs a
  // curvature rate no steering has. The straight is shortened then, in
  // quarters, down to none: the longest one that leaves a feasible path. The
  // path still ends at the entry on the pallet axis, heading along it.
  StatusOr<Path> full = Status::Internal("not planned");
  for (double share : {1.0, 0.75, 0.5, 0.25, 0.0}) {
    const double straight_length = share * goal.final_approach_length;
    const Posture approach_start = {goal.entry.x - straight_length * std::cos(goal.entry.theta),
                                    goal.entry.y - straight_length * std::sin(goal.entry.theta),
                                    goal.entry.theta, goal.entry.kappa};
    StatusOr<Path> path = solver.Solve(start, approach_start);
    if (path.ok()) {
      if (straight_length > 0.0) {
        CurvatureSegment straight;
        straight.length = straight_length;
        path->Append(straight);
      }
      return path;
    }
    if (share == 1.0) full = std::move(path);
  }
  // None: the reason of the full approach (bad input stays bad with any).
  return full.status().WithContext("approach start");
}

}  // namespace palletdock
