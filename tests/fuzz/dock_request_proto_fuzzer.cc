// Dock stream messages as palletdockd receives them: binary v1::DockRequest ->
// the handler's validation of each kind: PrepareDockStart for the start
// message (truck id, vehicle, mounting, prior, search, model),
// PrepareDockScan, PrepareDockImage and PrepareOdometry for the messages that
// follow (images against a small calibration, as a stream with a camera has).
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "palletdock/v1/palletdock_service.pb.h"
#include "server/dock_handler.h"
#include "tests/fuzz/expect_rejection.h"
#include "tests/fuzz/quiet_protobuf_log.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace palletdock;
  static const bool quiet = fuzz::QuietProtobufLog();
  (void)quiet;
  static const server::ServerOptions options;
  v1::DockRequest request;
  if (!request.ParseFromArray(data, static_cast<int>(size))) return 0;
  if (request.has_start()) {
    StatusOr<server::DockStartParams> params = server::PrepareDockStart(request.start(), options);
    if (!params.ok()) return fuzz::ExpectRejection(params.status()), 0;
    fuzz::Require(!params->truck_id.empty() && params->model != nullptr,
                  "an accepted start names its truck and model");
    fuzz::Require(params->session.pallet_prior.IsFinite(), "an accepted prior is finite");
  } else if (request.has_scan()) {
    StatusOr<LaserScan> scan = server::PrepareDockScan(request.scan(), options.limits);
    if (!scan.ok()) return fuzz::ExpectRejection(scan.status()), 0;
    fuzz::Require(ValidateScan(*scan).ok(), "an accepted scan is valid");
    fuzz::Require(static_cast<int>(scan->ranges.size()) <= options.limits.max_beams_per_scan,
                  "an accepted scan is within limits.max_beams_per_scan");
  } else if (request.has_image()) {
    // A 64 x 48 camera: small enough that accepted images decode quickly.
    static const CameraCalibration camera = [] {
      CameraCalibration c;
      c.image_width = 64;
      c.image_height = 48;
      c.camera_matrix << 50.0, 0.0, 32.0, 0.0, 50.0, 24.0, 0.0, 0.0, 1.0;
      return c;
    }();
    StatusOr<server::StampedImage> image =
        server::PrepareDockImage(request.image(), camera, options.limits);
    if (!image.ok()) return fuzz::ExpectRejection(image.status()), 0;
    fuzz::Require(image->bgr != nullptr && image->bgr->cols == camera.image_width &&
                      image->bgr->rows == camera.image_height && image->bgr->type() == CV_8UC3,
                  "an accepted image is 8-bit BGR of the calibration's size");
    fuzz::Require(std::isfinite(image->stamp), "an accepted image has a finite stamp");
  } else if (request.has_odometry()) {
    StatusOr<Posture> posture = server::PrepareOdometry(request.odometry());
    if (!posture.ok()) return fuzz::ExpectRejection(posture.status()), 0;
    fuzz::Require(posture->IsFinite(), "an accepted odometry posture is finite");
  }
  return 0;
}
