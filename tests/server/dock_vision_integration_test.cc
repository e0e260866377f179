// Dock streams with camera images: the session's localizations use the
// vision filter, and image input is checked against the calibration.
#include <gtest/gtest.h>
#include <signal.h>

#include <cmath>
#include <functional>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "client/lib/palletdock_client.h"
#include "client/palletctl/simulated_truck.h"
#include "core/sim/camera_renderer.h"
#include "proto/convert/calibration_adapter.h"
#include "proto/convert/path_adapter.h"
#include "proto/convert/pose_adapter.h"
#include "tests/server/server_process.h"

namespace palletdock {
namespace {

using testing::ServerProcess;

class DockVisionTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    server_ = new ServerProcess();
    std::string error;
    ASSERT_TRUE(server_->Start({}, &error)) << error;
  }
  static void TearDownTestSuite() {
    EXPECT_EQ(server_->Stop(SIGTERM, 15.0), 0);
    delete server_;
  }
  static ServerProcess* server_;
};
ServerProcess* DockVisionTest::server_ = nullptr;

TEST_F(DockVisionTest, DockingWithImagesReachesDockedAndVisionRemovesTheBoxBeside) {
  client::PalletdockClient client(server_->address());
  palletctl::SimulatedTruckOptions options;
  options.truck_id = "vision";
  options.seed = 41;
  options.image_rate = 5.0;
  // A box beside the pallet, inside the search window around the prior.
  SceneBox box;
  box.pose = {2.7, -0.65, 0.1};
  box.size_x = 0.4;
  box.size_y = 0.4;
  options.boxes = {box};
  const palletctl::SimulatedTruckResult r = palletctl::RunSimulatedTruck(client, options);
  ASSERT_TRUE(r.status.ok()) << client::DescribeStatus(r.status);
  EXPECT_TRUE(r.docked()) << r.final_state_name() << ": " << r.reason;
  EXPECT_GT(r.images_sent, 10);
  // The box's returns are laser points on something not pallet-coloured.
  EXPECT_GT(r.max_points_removed_by_vision, 5);
  // At the pallet's docking goal by the simulator's truth, with margin for
  // the fixes arriving later in truck time on a loaded machine (accuracy
  // itself is the docking tests' subject).
  EXPECT_LT(std::abs(r.lateral_error), 0.04);
  EXPECT_LT(std::abs(r.longitudinal_error), 0.06);
  EXPECT_NE(server_->Log().find("event=dock_start truck=vision model=euro vision=yes"),
            std::string::npos);

  // The same scene without the camera: nothing is removed.
  options.truck_id = "no-vision";
  options.image_rate = 0.0;
  const palletctl::SimulatedTruckResult plain = palletctl::RunSimulatedTruck(client, options);
  ASSERT_TRUE(plain.status.ok());
  EXPECT_EQ(plain.max_points_removed_by_vision, 0);
}

// Sends `requests` after a start on a fresh stream; its final status.
grpc::Status DockWith(client::PalletdockClient& client, const v1::DockStart& start,
                      const std::vector<v1::DockRequest>& requests) {
  std::unique_ptr<client::DockStream> stream;
  v1::DockResponse first;
  client::BackoffOptions once;
  once.max_attempts = 1;
  const grpc::Status opened = client.OpenDock(start, once, &stream, &first);
  if (!opened.ok()) return opened;
  for (const v1::DockRequest& r : requests) stream->Send(r);
  stream->CloseSend();
  return stream->Finish();
}

TEST_F(DockVisionTest, BadImageInputNamesTheField) {
  client::PalletdockClient client(server_->address());
  const CameraCalibration calibration = SimulatedForkliftCamera();
  cv::Mat small(240, 320, CV_8UC3, cv::Scalar(40, 80, 120));
  cv::Mat right(calibration.image_height, calibration.image_width, CV_8UC3,
                cv::Scalar(40, 80, 120));
  auto image_of = [](const cv::Mat& bgr, bool stamped) {
    std::vector<unsigned char> png;
    cv::imencode(".png", bgr, png);
    v1::DockRequest r;
    r.mutable_image()->mutable_image()->set_data(png.data(), png.size());
    if (stamped) r.mutable_image()->set_stamp(0.1);
    return r;
  };
  v1::DockStart start;
  start.set_truck_id("bad-image");
  *start.mutable_pallet_prior() = PoseToProto({3.0, 0.4, 0.1});
  v1::DockStart with_camera = start;
  *with_camera.mutable_calibration() = CalibrationToProto(calibration);
  v1::DockStart bad_camera = with_camera;
  bad_camera.mutable_calibration()->set_image_width(-5);
  struct Case {
    const char* field;
    v1::DockStart start;
    std::vector<v1::DockRequest> requests;
  };
  v1::DockRequest garbage = image_of(right, true);
  garbage.mutable_image()->mutable_image()->set_data("not an image");
  const std::vector<Case> cases = {
      {"image: the stream's start message gave no calibration", start, {image_of(right, true)}},
      {"image.image: 320 x 240 pixels", with_camera, {image_of(small, true)}},
      {"image.stamp: missing", with_camera, {image_of(right, false)}},
      {"image.image.data", with_camera, {garbage}},
      {"start.calibration.image_width", bad_camera, {}},
  };
  for (const Case& c : cases) {
    const grpc::Status status = DockWith(client, c.start, c.requests);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT)
        << c.field << ": " << status.error_message();
    EXPECT_EQ(status.error_message().rfind(c.field, 0), 0u)
        << "'" << status.error_message() << "' should start with " << c.field;
  }
  // A right image is taken.
  EXPECT_TRUE(DockWith(client, with_camera, {image_of(right, true)}).ok());
}

}  // namespace
}  // namespace palletdock
