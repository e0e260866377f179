#include "proto/convert/pose_adapter.h"

namespace palletdock {

StatusOr<Pose2d> PoseFromProto(const v1::Pose2D& pose) {
  if (!pose.has_x()) return Status::InvalidArgument("x: missing");
  if (!pose.has_y()) return Status::InvalidArgument("y: missing");
  if (!pose.has_theta()) return Status::InvalidArgument("theta: missing (radians)");
  return Pose2d{pose.x(), pose.y(), pose.theta()};
}

v1::Pose2D PoseToProto(const Pose2d& pose) {
  v1::Pose2D proto;
  proto.set_x(pose.x);
  proto.set_y(pose.y);
  proto.set_theta(pose.theta);
  return proto;
}

}  // namespace palletdock
