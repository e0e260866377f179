#ifndef PALLETDOCK_PROTO_CONVERT_CALIBRATION_ADAPTER_H_
#define PALLETDOCK_PROTO_CONVERT_CALIBRATION_ADAPTER_H_

#include <string>

#include "core/common/status.h"
#include "core/vision/camera_calibration.h"
#include "palletdock/v1/calibration.pb.h"

namespace palletdock {

// Every field of docs/formats.md must be present with its count of numbers
// ("camera_matrix: expected 9 numbers, got 4"); then CameraCalibration's own
// validation, whose errors name the field too.
StatusOr<CameraCalibration> CalibrationFromProto(const v1::CameraCalibration& proto);

v1::CameraCalibration CalibrationToProto(const CameraCalibration& calibration);

// Reads a calibration JSON file; errors are prefixed with the path.
StatusOr<CameraCalibration> ReadCalibrationFile(const std::string& path);

// The calibration as one line of JSON (docs/formats.md field names).
std::string CalibrationToJson(const CameraCalibration& calibration);

}  // namespace palletdock

#endif  // PALLETDOCK_PROTO_CONVERT_CALIBRATION_ADAPTER_H_
