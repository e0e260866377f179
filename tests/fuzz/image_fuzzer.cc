// The image of a Localize call: encoded (PNG/JPEG, encoding "") or raw
// (mono8, rgb8, bgr8 with width and height) bytes through the handler's
// decode and size checks and on into the colour point filter, in an otherwise
// valid call, so that every input reaches the image code.
//
// Input layout: byte 0 picks the encoding (0 "", 1 mono8, 2 rgb8, 3 bgr8,
// anything else an unknown name); for raw encodings bytes 1-2 and 3-4 are the
// width and height (little endian); the rest is Image.data.
#include <cstddef>
#include <cstdint>
#include <string>

#include "palletdock/v1/palletdock_service.pb.h"
#include "server/localize_handler.h"
#include "tests/fuzz/expect_rejection.h"
#include "tests/fuzz/fuzz_server_options.h"

namespace {

// A 32 x 24 camera looking along the LIDAR's x axis, a pallet prior 2 m ahead
// and one scan of beams that all hit 2 m: everything valid but the image.
palletdock::v1::LocalizeCall ValidCallWithoutImage() {
  palletdock::v1::LocalizeCall call;
  palletdock::v1::LaserScan* scan = call.mutable_request()->add_scans();
  scan->set_angle_min(-0.5);
  scan->set_angle_increment(0.01);
  scan->set_range_min(0.05);
  scan->set_range_max(30.0);
  for (int i = 0; i <= 100; ++i) scan->add_ranges(2.0);
  palletdock::v1::Pose2D* prior = call.mutable_request()->mutable_prior();
  prior->set_x(2.0);
  prior->set_y(0.0);
  prior->set_theta(0.0);
  palletdock::v1::CameraCalibration* c = call.mutable_calibration();
  c->set_image_width(32);
  c->set_image_height(24);
  for (double v : {20.0, 0.0, 16.0, 0.0, 20.0, 12.0, 0.0, 0.0, 1.0}) c->add_camera_matrix(v);
  for (int i = 0; i < 5; ++i) c->add_dist_coeffs(0.0);
  // camera x = -lidar y, camera y = -lidar z, camera z = lidar x
  for (double v : {0.0, -1.0, 0.0, 0.0, 0.0, -1.0, 1.0, 0.0, 0.0}) c->add_rotation(v);
  for (int i = 0; i < 3; ++i) c->add_translation(0.0);
  return call;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace palletdock;
  static const server::ServerOptions options = fuzz::FuzzServerOptions();
  static const v1::LocalizeCall base = ValidCallWithoutImage();
  if (size < 1) return 0;
  v1::LocalizeCall call = base;
  v1::Image* image = call.mutable_image();
  static const char* const kEncodings[] = {"", "mono8", "rgb8", "bgr8"};
  image->set_encoding(data[0] < 4 ? kEncodings[data[0]] : "yuv422");
  size_t at = 1;
  if (data[0] != 0 && size >= 5) {
    image->set_width(data[1] | (data[2] << 8));
    image->set_height(data[3] | (data[4] << 8));
    at = 5;
  }
  image->set_data(std::string(reinterpret_cast<const char*>(data) + at, size - at));
  StatusOr<LocalizeJob> job = server::PrepareLocalizeJob(call, options);
  if (!job.ok()) {
    fuzz::ExpectRejection(job.status());
    return 0;
  }
  // The image is decoded on the pool thread the call runs on (PrepareVision).
  if (Status s = server::PrepareVision(&*job); !s.ok()) {
    fuzz::ExpectRejection(s);
    return 0;
  }
  fuzz::Require(job->vision_filter != nullptr, "an accepted image gives a colour filter");
  return 0;
}
