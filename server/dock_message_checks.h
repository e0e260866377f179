#ifndef PALLETDOCK_SERVER_DOCK_MESSAGE_CHECKS_H_
#define PALLETDOCK_SERVER_DOCK_MESSAGE_CHECKS_H_

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "core/common/status.h"
#include "core/planning/posture.h"
#include "core/scan/laser_scan.h"
#include "core/vision/camera_calibration.h"
#include "palletdock/v1/palletdock_service.pb.h"
#include "server/dock_session_slot.h"
#include "server/image_memory_budget.h"
#include "server/server_options.h"

namespace palletdock::server {

// An odometry message of the stream checked and translated; errors name the
// field ("odometry.stamp: missing").
StatusOr<Posture> PrepareOdometry(const v1::Odometry& odometry);

// A scan message of the stream checked against `limits` and translated; errors
// name the field ("scan.ranges: ...").
StatusOr<LaserScan> PrepareDockScan(const v1::LaserScan& scan, const RequestLimits& limits);

// An image message of the stream decoded and checked against the stream's
// calibration (its size must be the calibration's) and `limits`; errors name
// the field ("image.image: 320 x 240 pixels, but start.calibration ...").
// The size its header states is checked before decoding, and with a
// `budget` the decoded bytes are reserved from it first: when they do not
// fit, the image is dropped (an answer without `bgr`), not an error.
StatusOr<StampedImage> PrepareDockImage(const v1::DockImage& image,
                                        const std::optional<CameraCalibration>& calibration,
                                        const RequestLimits& limits,
                                        ImageMemoryBudget* budget = nullptr);

// Decoded images a session keeps (at most 4, fewer for large images so that
// they fit limits.max_session_image_bytes; at least 1).
size_t ImagesKept(const CameraCalibration& calibration, const RequestLimits& limits);

// Bytes of one decoded (8-bit BGR) image of the calibration's size.
int64_t DecodedImageBytes(const CameraCalibration& calibration);

// OK when |value| <= bound, else InvalidArgument naming `field` and the bound.
Status CheckBound(double value, double bound, const std::string& field, const char* unit);

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_DOCK_MESSAGE_CHECKS_H_
