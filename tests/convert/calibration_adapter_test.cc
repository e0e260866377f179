// The calibration file of docs/formats.md through the adapters.
#include "proto/convert/calibration_adapter.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "core/sim/camera_renderer.h"
#include "palletdock/v1/calibration.pb.h"
#include "proto/convert/json_io.h"
#include "tests/support/temp_dir.h"

namespace palletdock {
namespace {

TEST(CalibrationAdapterTest, RoundTripKeepsEveryField) {
  CameraCalibration c = SimulatedForkliftCamera();
  c.extrinsic_rms = 0.004;
  c.reprojection_rms = 0.15;
  Eigen::Matrix<double, 6, 6> cov = Eigen::Matrix<double, 6, 6>::Identity() * 1e-6;
  cov(0, 3) = cov(3, 0) = 2e-7;
  c.extrinsic_covariance = cov;
  const std::string json = CalibrationToJson(c);
  for (const char* field : {"\"image_width\"", "\"image_height\"", "\"camera_matrix\"",
                            "\"dist_coeffs\"", "\"rotation\"", "\"translation\""})
    EXPECT_NE(json.find(field), std::string::npos) << field;
  v1::CameraCalibration proto;
  ASSERT_TRUE(JsonToMessage(json, &proto).ok());
  const StatusOr<CameraCalibration> back = CalibrationFromProto(proto);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->image_width, 640);
  EXPECT_TRUE(back->camera_matrix.isApprox(c.camera_matrix));
  EXPECT_TRUE(back->rotation.isApprox(c.rotation));
  EXPECT_TRUE(back->translation.isApprox(c.translation));
  EXPECT_EQ(back->dist_coeffs, c.dist_coeffs);
  ASSERT_TRUE(back->extrinsic_covariance.has_value());
  EXPECT_TRUE(back->extrinsic_covariance->isApprox(cov));
}

TEST(CalibrationAdapterTest, ErrorsNameTheField) {
  const std::string path = (ProcessTempDir() / "calib_bad.json").string();
  auto read = [&](const std::string& text) {
    std::ofstream(path) << text;
    return ReadCalibrationFile(path).status();
  };
  const std::string good_tail =
      "\"dist_coeffs\": [], \"rotation\": [1,0,0,0,1,0,0,0,1], \"translation\": [0,0,0]}";
  EXPECT_NE(
      read("{\"image_height\": 480, \"camera_matrix\": [300,0,320,0,300,240,0,0,1], " + good_tail)
          .message()
          .find("image_width: missing"),
      std::string::npos);
  EXPECT_NE(read("{\"image_width\": 640, \"image_height\": 480, \"camera_matrix\": [300,0,320], " +
                 good_tail)
                .message()
                .find("camera_matrix: expected 9 numbers, got 3"),
            std::string::npos);
  EXPECT_NE(read("{\"image_width\": 640, \"image_height\": 480, \"camera_matrix\": "
                 "[300,0,320,0,300,240,0,0,1], \"dist_coeffs\": [], \"rotation\": "
                 "[2,0,0,0,1,0,0,0,1], \"translation\": [0,0,0]}")
                .message()
                .find("rotation: must be a rotation"),
            std::string::npos);
  const Status unknown = read("{\"image_width\": 640, \"colour\": 1}");
  EXPECT_EQ(unknown.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(unknown.message().find(path), std::string::npos);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace palletdock
