#ifndef PALLETDOCK_CORE_PLANNING_APPROACH_CORRIDOR_H_
#define PALLETDOCK_CORE_PLANNING_APPROACH_CORRIDOR_H_

#include <Eigen/Core>
#include <array>
#include <string>

#include "core/common/status.h"
#include "core/geometry/pose2d.h"
#include "core/planning/docking_goal.h"

namespace palletdock {

// The truck's size where it matters for entering a pallet.
struct TruckDimensions {
  // Across the truck's widest part at and behind its control point (chassis,
  // mast, wheels): a three-wheel electric counterbalance truck of 1.5 t, the
  // kind TricycleForkliftModel simulates, is about 1.05 m wide. A site adds
  // the clearance it wants to keep to this figure.
  double width = 1.05;  // m

  bool IsValid(std::string* error) const;
};

// An axis-aligned rectangle in a pallet's entry frame (docs/formats.md: the
// entry face's centre, x into the pallet): x in [min_x, max_x], y in
// [-half_width, half_width].
struct CorridorRectangle {
  double min_x = 0.0;
  double max_x = 0.0;
  double half_width = 0.0;

  bool Contains(const Eigen::Vector2d& p) const;
  // Counter-clockwise corners in the parent frame of `entry_pose`.
  std::array<Eigen::Vector2d, 4> CornersAt(const Pose2d& entry_pose) const;
};

// What the truck sweeps in front of an entry face on its final straight
// approach (core/planning/docking_goal.h): the planner's path ends with
// `final_approach_length` of straight line on the face's axis, at whose end
// the control point stands `standoff` before the face. The control point is
// the truck's front (the fork carriage, where the scanner sits); ahead of it
// only the forks, which enter the face and are no wider than it. So:
// - near: from the face out to `standoff`, as wide as the face (the forks);
// - far: from `standoff` out to `standoff + final_approach_length`, where the
//   straight begins, as wide as the truck (TruckDimensions::width).
// Before the straight the truck turns along a path that depends on where it
// starts; that part is the planner's to keep free, not the pallet's.
// Anything standing in either rectangle stops the truck: the pallet is
// blocked (LocalizeVerdict::kBlocked).
struct ApproachCorridor {
  CorridorRectangle near;
  CorridorRectangle far;

  // How far the corridor reaches out from the face, metres.
  double Depth() const { return -far.min_x; }
  // Whether `p`, a point in the entry frame, lies in the corridor.
  bool Contains(const Eigen::Vector2d& p) const { return near.Contains(p) || far.Contains(p); }
};

// The corridor before an entry face `face_width` metres wide. With the
// defaults (standoff 0.3 m, final approach 0.8 m, truck 1.05 m) before a EUR
// pallet's 0.8 m face: near x in [-0.3, 0], |y| <= 0.4; far x in [-1.1, -0.3],
// |y| <= 0.525. A negative standoff (the control point ending inside the
// pallet) leaves no near part; a final approach of 0 no far part (an empty
// rectangle, min_x == max_x). Errors: InvalidArgument naming the field
// (docking.*, truck.width, face_width).
StatusOr<ApproachCorridor> ComputeApproachCorridor(double face_width, const TruckDimensions& truck,
                                                   const DockingGoalOptions& docking);

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_PLANNING_APPROACH_CORRIDOR_H_
