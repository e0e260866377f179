// Calibration against the simulator's known camera: intrinsics from rendered
// chessboards, extrinsics after Zhang & Pless from board poses seen by both
// sensors.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>

#include "core/common/random.h"
#include "core/geometry/angle.h"
#include "core/sim/calibration_board.h"
#include "core/sim/camera_renderer.h"
#include "core/sim/lidar_simulator.h"
#include "core/sim/scanner.h"
#include "core/vision/extrinsic_calibration.h"
#include "core/vision/intrinsic_calibration.h"

namespace palletdock {
namespace {

// A standing board is scanned as the truck scans a pallet: 10 scans averaged.
constexpr int kScansPerPose = 10;

// An A0-sized board (9 x 6 inner corners of 10 cm): the wide-angle camera
// needs it large to find its plane well.
ChessboardSpec Board() {
  ChessboardSpec board;
  board.columns = 9;
  board.rows = 6;
  board.square = 0.10;
  return board;
}

double RotationErrorDeg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return RadToDeg(Eigen::AngleAxisd(a * b.transpose()).angle());
}

// One calibration from `poses` boards: corners are the true corners'
// projections with `corner_sigma` px of noise, scans have `range_sigma`.
StatusOr<ExtrinsicCalibrationResult> CalibrateOnce(std::uint64_t seed, int poses,
                                                   double corner_sigma, double range_sigma) {
  const CameraCalibration camera = SimulatedForkliftCamera();
  const ChessboardSpec board = Board();
  ScannerSpec scanner = SickS3000();
  scanner.range_sigma = range_sigma;
  scanner.range_quantization = 0.0;
  Rng rng(Rng::Derive(seed, 3));
  std::vector<BoardObservation> observations;
  for (int i = 0; i < poses; ++i) {
    const std::uint64_t pose_seed = Rng::Derive(seed, 100 + i);
    const StatusOr<CalibrationBoard> held =
        SampleCalibrationBoard(board, camera, CameraRenderOptions().lidar_height, pose_seed);
    if (!held.ok()) return held.status();
    std::vector<Eigen::Vector3d> corners;
    for (const Eigen::Vector3d& c : board.CornerPositions())
      corners.push_back(held->board_in_lidar * c);
    std::vector<Eigen::Vector2d> pixels;
    std::vector<bool> in_front;
    ProjectLidarPoints(camera, corners, &pixels, &in_front);
    std::vector<cv::Point2f> detected;
    for (const Eigen::Vector2d& p : pixels)
      detected.emplace_back(static_cast<float>(p.x() + rng.Normal(0.0, corner_sigma)),
                            static_cast<float>(p.y() + rng.Normal(0.0, corner_sigma)));
    StatusOr<BoardObservation> obs = BoardPlaneFromCorners(detected, board, camera);
    if (!obs.ok()) return obs.status();
    const std::vector<LaserScan> scans =
        *SimulateScans(held->scene, scanner, kScansPerPose, Rng::Derive(pose_seed, 1));
    BoardPointOptions window;
    window.min_angle = held->bearing - 0.4;
    window.max_angle = held->bearing + 0.4;
    const StatusOr<std::vector<Eigen::Vector2d>> points = ExtractBoardPoints(scans, window);
    if (!points.ok()) return points.status();
    obs->laser_points = *points;
    observations.push_back(*obs);
  }
  return CalibrateExtrinsics(observations, ExtrinsicCalibrationOptions(), &camera);
}

TEST(ExtrinsicCalibrationTest, ExactDataGiveTheTruth) {
  const CameraCalibration camera = SimulatedForkliftCamera();
  const StatusOr<ExtrinsicCalibrationResult> r = CalibrateOnce(1, 10, 0.0, 0.0);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_LT(RotationErrorDeg(r->rotation, camera.rotation), 1e-3);
  EXPECT_LT((r->translation - camera.translation).norm(), 1e-5);
  EXPECT_LT(RotationErrorDeg(r->initial_rotation, camera.rotation), 1e-3);
  EXPECT_LT(r->rms, 1e-6);
}

// The bar is 5 mm and 0.2 deg from 10 poses with 10 mm range noise
// and 0.3 px corner noise, for each calibration. The joint refinement of the
// extrinsics with every board pose reaches it in 47 of these 50 seeded
// calibrations (96 of 100 on seeds 7000-7099, worst 6 mm / 0.28 deg); the
// bound asks for 90 %. Its covariance must be honest: the 6-DoF error's squared
// Mahalanobis distance (NEES) is chi-square with 6 degrees of freedom, so
// its mean over 50 calibrations lies within about 3 standard errors
// (sqrt(12 / 50) = 0.49) of 6.
TEST(ExtrinsicCalibrationTest, NoisyTenPoses) {
  const CameraCalibration camera = SimulatedForkliftCamera();
  int within = 0;
  double sum_t = 0.0, sum_r = 0.0, worst_t = 0.0, worst_r = 0.0, sum_nees = 0.0;
  const int trials = 50;
  for (int k = 0; k < trials; ++k) {
    const StatusOr<ExtrinsicCalibrationResult> r = CalibrateOnce(1000 + k, 10, 0.3, 0.01);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    const double t_err = (r->translation - camera.translation).norm();
    const double r_err = RotationErrorDeg(r->rotation, camera.rotation);
    sum_t += t_err;
    sum_r += r_err;
    worst_t = std::max(worst_t, t_err);
    worst_r = std::max(worst_r, r_err);
    if (t_err <= 0.005 && r_err <= 0.2) ++within;
    // 6-DoF error in the covariance's parameters: rotation vector, translation.
    Eigen::Matrix<double, 6, 1> e;
    const Eigen::AngleAxisd est(r->rotation), truth(camera.rotation);
    e.head<3>() = est.angle() * est.axis() - truth.angle() * truth.axis();
    e.tail<3>() = r->translation - camera.translation;
    sum_nees += e.dot(r->covariance.ldlt().solve(e));
  }
  std::printf(
      "extrinsics: %d of %d within 5 mm / 0.2 deg; mean %.2f mm %.3f deg, worst %.2f mm "
      "%.3f deg; mean NEES %.2f (6 expected)\n",
      within, trials, 1e3 * sum_t / trials, sum_r / trials, 1e3 * worst_t, worst_r,
      sum_nees / trials);
  EXPECT_GE(within, 9 * trials / 10);
  EXPECT_GT(sum_nees / trials, 4.5);
  EXPECT_LT(sum_nees / trials, 7.5);
}

TEST(ExtrinsicCalibrationTest, TooFewOrAlikePosesAreRefused) {
  BoardObservation o;
  o.normal = Eigen::Vector3d(0, 0, 1);
  o.distance = 2.0;
  o.laser_points = {{2.0, 0.0}, {2.0, 0.5}, {2.0, -0.5}};
  EXPECT_EQ(CalibrateExtrinsics({o, o}).status().code(), StatusCode::kInvalidArgument);
  const StatusOr<ExtrinsicCalibrationResult> alike = CalibrateExtrinsics({o, o, o, o});
  ASSERT_FALSE(alike.ok());
  EXPECT_NE(alike.status().message().find("observations"), std::string::npos);
}

TEST(ExtrinsicCalibrationTest, BoardPointsComeFromTheWindowOnly) {
  Scene scene;
  scene.walls.push_back({{2.0, -0.3}, {2.0, 0.3}});  // the board
  scene.walls.push_back({{3.0, 1.5}, {3.0, 2.5}});   // something else, outside the window
  const LaserScan scan = (*SimulateScans(scene, SickS3000(), 1, 5))[0];
  BoardPointOptions window;
  window.min_angle = -0.3;
  window.max_angle = 0.3;
  const StatusOr<std::vector<Eigen::Vector2d>> points = ExtractBoardPoints({scan}, window);
  ASSERT_TRUE(points.ok()) << points.status().ToString();
  EXPECT_GT(points->size(), 50u);
  for (const Eigen::Vector2d& p : *points) {
    EXPECT_NEAR(p.x(), 2.0, 0.05);
    EXPECT_LE(std::abs(p.y()), 0.3);
  }
  window.min_angle = 1.0;
  window.max_angle = 1.2;
  EXPECT_EQ(ExtractBoardPoints({scan}, window).status().code(), StatusCode::kNotFound);
}

// Intrinsics from 15 rendered, detected boards: focal length within 0.5 %.
TEST(IntrinsicCalibrationTest, FifteenRenderedBoardsGiveTheFocalLength) {
  const CameraCalibration camera = SimulatedForkliftCamera();
  CameraRenderOptions render;
  render.supersampling = 2;
  const CameraRenderer renderer = *CameraRenderer::Create(camera, render);
  const ChessboardSpec board = Board();
  std::vector<std::vector<cv::Point2f>> views;
  for (std::uint64_t seed = 0; seed < 30 && views.size() < 15; ++seed) {
    const StatusOr<CalibrationBoard> held =
        SampleCalibrationBoard(board, camera, render.lidar_height, 5000 + seed);
    ASSERT_TRUE(held.ok());
    const RenderedImage image =
        *renderer.RenderChessboard(board, held->board_in_lidar, Lighting(), seed);
    const StatusOr<std::vector<cv::Point2f>> corners = DetectChessboard(image.bgr, board);
    if (corners.ok()) views.push_back(*corners);
  }
  ASSERT_EQ(views.size(), 15u);
  const StatusOr<IntrinsicCalibrationResult> r =
      CalibrateIntrinsics(views, board, cv::Size(camera.image_width, camera.image_height));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  const double fx = r->calibration.camera_matrix(0, 0), fy = r->calibration.camera_matrix(1, 1);
  std::printf("intrinsics: RMS %.3f px, fx %.2f fy %.2f (true %.2f), cx %.2f, cy %.2f\n", r->rms,
              fx, fy, camera.camera_matrix(0, 0), r->calibration.camera_matrix(0, 2),
              r->calibration.camera_matrix(1, 2));
  EXPECT_NEAR(fx / camera.camera_matrix(0, 0), 1.0, 0.005);
  EXPECT_NEAR(fy / camera.camera_matrix(1, 1), 1.0, 0.005);
  EXPECT_LT(r->rms, 0.5);
}

TEST(IntrinsicCalibrationTest, BlankImageHasNoBoard) {
  const cv::Mat blank(480, 640, CV_8UC3, cv::Scalar::all(128));
  EXPECT_EQ(DetectChessboard(blank, Board()).status().code(), StatusCode::kNotFound);
}

}  // namespace
}  // namespace palletdock
