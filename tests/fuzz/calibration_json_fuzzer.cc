// A camera calibration file (docs/formats.md) as palletctl localize --calib and
// palletctl calibrate read it: JSON -> v1::CameraCalibration -> adapter ->
// CameraCalibration::Validate.
#include <cstddef>
#include <cstdint>
#include <string>

#include "proto/convert/calibration_adapter.h"
#include "tests/fuzz/expect_rejection.h"
#include "tests/fuzz/scratch_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace palletdock;
  static fuzz::ScratchFile file("calibration.json");
  StatusOr<CameraCalibration> read = ReadCalibrationFile(file.Write(data, size));
  if (!read.ok()) {
    fuzz::ExpectRejection(read.status());
    return 0;
  }
  // palletctl calibrate writes CalibrationToJson: an accepted calibration
  // must read back as itself.
  const std::string json = CalibrationToJson(*read);
  StatusOr<CameraCalibration> again =
      ReadCalibrationFile(file.Write(reinterpret_cast<const uint8_t*>(json.data()), json.size()));
  fuzz::Require(again.ok(), "a written calibration reads back");
  fuzz::Require(
      again->image_width == read->image_width && again->image_height == read->image_height &&
          again->camera_matrix == read->camera_matrix && again->dist_coeffs == read->dist_coeffs &&
          again->rotation == read->rotation && again->translation == read->translation,
      "a written calibration reads back unchanged");
  return 0;
}
