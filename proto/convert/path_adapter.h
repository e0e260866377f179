#ifndef PALLETDOCK_PROTO_CONVERT_PATH_ADAPTER_H_
#define PALLETDOCK_PROTO_CONVERT_PATH_ADAPTER_H_

#include <string>

#include "core/common/status.h"
#include "core/planning/path.h"
#include "core/planning/posture.h"
#include "core/planning/velocity_profile.h"
#include "palletdock/v1/planning.pb.h"

namespace palletdock {

v1::Posture PostureToProto(const Posture& posture);
// All four fields must be present ("kappa: missing"); callers prefix the
// field name ("start").
StatusOr<Posture> PostureFromProto(const v1::Posture& posture);

// The path of docs/formats.md: start, goal, segments and samples every
// `sample_step` metres (positive); with a profile each sample carries its
// planned speed and the path its duration.
v1::Path PathToProto(const Path& path, const Posture& goal, double sample_step,
                     const VelocityProfile* profile = nullptr);
// Start and segments (samples are derived data and ignored). Errors name
// the field: "segments[1].kappa: expected 4 coefficients".
StatusOr<Path> PathFromProto(const v1::Path& path);

// One JSON line of a path, snake_case field names (docs/formats.md).
std::string PathToJson(const v1::Path& path);

}  // namespace palletdock

#endif  // PALLETDOCK_PROTO_CONVERT_PATH_ADAPTER_H_
