#ifndef PALLETDOCK_PROTO_CONVERT_POSE_ADAPTER_H_
#define PALLETDOCK_PROTO_CONVERT_POSE_ADAPTER_H_

#include "core/common/status.h"
#include "core/geometry/pose2d.h"
#include "palletdock/v1/geometry.pb.h"

namespace palletdock {

// x, y and theta must all be present ("theta: missing"); finiteness is the
// core validation's job. Callers prefix the field ("prior").
StatusOr<Pose2d> PoseFromProto(const v1::Pose2D& pose);

v1::Pose2D PoseToProto(const Pose2d& pose);

}  // namespace palletdock

#endif  // PALLETDOCK_PROTO_CONVERT_POSE_ADAPTER_H_
