#include "core/planning/approach_corridor.h"

#include <algorithm>
#include <cmath>

namespace palletdock {

bool TruckDimensions::IsValid(std::string* error) const {
  // No truck is narrower than a hand pallet truck's 0.5 m nor wider than 5 m.
  if (!(std::isfinite(width) && width >= 0.3 && width <= 5.0)) {
    if (error) *error = "truck.width: must be in [0.3, 5] m";
    return false;
  }
  return true;
}

bool CorridorRectangle::Contains(const Eigen::Vector2d& p) const {
  return min_x < max_x && p.x() >= min_x && p.x() <= max_x && std::abs(p.y()) <= half_width;
}

std::array<Eigen::Vector2d, 4> CorridorRectangle::CornersAt(const Pose2d& entry_pose) const {
  return {entry_pose.Transform({min_x, -half_width}), entry_pose.Transform({max_x, -half_width}),
          entry_pose.Transform({max_x, half_width}), entry_pose.Transform({min_x, half_width})};
}

StatusOr<ApproachCorridor> ComputeApproachCorridor(double face_width, const TruckDimensions& truck,
                                                   const DockingGoalOptions& docking) {
  std::string error;
  if (!docking.IsValid(&error)) return Status::InvalidArgument(error);
  if (!truck.IsValid(&error)) return Status::InvalidArgument(error);
  if (!(std::isfinite(face_width) && face_width > 0.0))
    return Status::InvalidArgument("face_width: must be a positive number of metres");
  // The control point's stop, and where the straight begins, measured out
  // from the face (positive: in front of it).
  const double stop = std::max(0.0, docking.standoff);
  const double start = std::max(stop, docking.standoff + docking.final_approach_length);
  ApproachCorridor corridor;
  corridor.near = {-stop, 0.0, 0.5 * face_width};
  corridor.far = {-start, -stop, 0.5 * truck.width};
  return corridor;
}

}  // namespace palletdock
