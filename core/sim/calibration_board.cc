#include "core/sim/calibration_board.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/common/random.h"

namespace palletdock {
namespace {

constexpr int kTries = 500;
constexpr double kImageMargin = 20.0;
constexpr double kMinCut = 0.25;
constexpr double kMaxIncidence = 65.0 * M_PI / 180.0;

double Deg(double d) { return d * M_PI / 180.0; }

// A random board pose 0.7 to 1.4 m ahead within 20 degrees of the sensor's
// axis, turned up to 60 degrees about the vertical and across and 30 about
// its normal from `facing`, lowered until its lowest corner is just above
// the floor.
Eigen::Isometry3d RandomBoardPose(const ChessboardSpec& board, const Eigen::Matrix3d& facing,
                                  double lidar_height, Rng* rng) {
  const Eigen::Vector3d grid_centre(0.5 * (board.columns - 1) * board.square,
                                    0.5 * (board.rows - 1) * board.square, 0.0);
  const double range = rng->Uniform(0.7, 1.4);
  const double bearing = rng->Uniform(Deg(-20), Deg(20));
  const Eigen::Vector3d centre(range * std::cos(bearing), range * std::sin(bearing), 0.0);
  const Eigen::Matrix3d turn =
      (Eigen::AngleAxisd(bearing + rng->Uniform(Deg(-60), Deg(60)), Eigen::Vector3d::UnitZ()) *
       Eigen::AngleAxisd(rng->Uniform(Deg(-60), Deg(60)), Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(rng->Uniform(Deg(-30), Deg(30)), Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = turn * facing;
  pose.translation() = centre - pose.linear() * grid_centre;
  double lowest = 1e9;
  for (double x : {board.min_x(), board.max_x()}) {
    for (double y : {board.min_y(), board.max_y()})
      lowest = std::min(lowest, (pose * Eigen::Vector3d(x, y, 0.0)).z());
  }
  pose.translation().z() += -lidar_height + rng->Uniform(0.005, 0.04) - lowest;
  return pose;
}

// Whether every corner of the board at `pose` is in front of the camera and
// inside the image, kImageMargin pixels from its border.
bool CornersInView(const ChessboardSpec& board, const Eigen::Isometry3d& pose,
                   const CameraCalibration& camera) {
  std::vector<Eigen::Vector3d> corners;
  for (const Eigen::Vector3d& c : board.CornerPositions()) corners.push_back(pose * c);
  std::vector<Eigen::Vector2d> pixels;
  std::vector<bool> in_front;
  ProjectLidarPoints(camera, corners, &pixels, &in_front);
  for (size_t i = 0; i < pixels.size(); ++i) {
    if (!(in_front[i] && pixels[i].x() >= kImageMargin && pixels[i].y() >= kImageMargin &&
          pixels[i].x() <= camera.image_width - kImageMargin &&
          pixels[i].y() <= camera.image_height - kImageMargin))
      return false;
  }
  return true;
}

// The scan plane z = 0 in board coordinates: o_z + a x_z + b y_z = 0,
// clipped to the board's rectangle (Liang-Barsky): its ends `a` and `b` in
// the LIDAR frame, or false when the cut is shorter than kMinCut.
bool ScanCut(const ChessboardSpec& board, const Eigen::Isometry3d& pose, Eigen::Vector3d* a,
             Eigen::Vector3d* b) {
  const Eigen::Vector3d o = pose.translation(), ax = pose.linear().col(0),
                        ay = pose.linear().col(1);
  const Eigen::Vector2d g(ax.z(), ay.z());
  if (g.norm() < 1e-6) return false;
  const Eigen::Vector2d q0 = -o.z() * g / g.squaredNorm();
  const Eigen::Vector2d dir(-g.y(), g.x());
  double s0 = -1e9, s1 = 1e9;
  const double lo[2] = {board.min_x(), board.min_y()}, hi[2] = {board.max_x(), board.max_y()};
  bool empty = false;
  for (int k = 0; k < 2 && !empty; ++k) {
    if (std::abs(dir[k]) < 1e-12) {
      empty = q0[k] < lo[k] || q0[k] > hi[k];
      continue;
    }
    double t0 = (lo[k] - q0[k]) / dir[k], t1 = (hi[k] - q0[k]) / dir[k];
    if (t0 > t1) std::swap(t0, t1);
    s0 = std::max(s0, t0);
    s1 = std::min(s1, t1);
  }
  if (empty || s1 - s0 < kMinCut / dir.norm()) return false;
  *a = pose * Eigen::Vector3d(q0.x() + s0 * dir.x(), q0.y() + s0 * dir.y(), 0);
  *b = pose * Eigen::Vector3d(q0.x() + s1 * dir.x(), q0.y() + s1 * dir.y(), 0);
  return true;
}

}  // namespace

StatusOr<CalibrationBoard> SampleCalibrationBoard(const ChessboardSpec& board,
                                                  const CameraCalibration& camera,
                                                  double lidar_height, std::uint64_t seed) {
  if (!(std::isfinite(lidar_height) && lidar_height > 0.0 && lidar_height < 2.0))
    return Status::InvalidArgument("lidar_height: must be in (0, 2) metres");
  if (std::string error; !board.IsValid(&error)) return Status::InvalidArgument("board." + error);
  if (Status s = camera.Validate(); !s.ok()) return s.WithContext("camera");
  Rng rng(Rng::Derive(seed, 11));
  // Facing the sensor: columns to the sensor's right, rows downwards, board z
  // away from the sensor.
  Eigen::Matrix3d facing;
  facing.col(0) = Eigen::Vector3d(0, -1, 0);
  facing.col(1) = Eigen::Vector3d(0, 0, -1);
  facing.col(2) = Eigen::Vector3d(1, 0, 0);
  for (int attempt = 0; attempt < kTries; ++attempt) {
    const Eigen::Isometry3d pose = RandomBoardPose(board, facing, lidar_height, &rng);
    if (!CornersInView(board, pose, camera)) continue;
    Eigen::Vector3d a, b;
    if (!ScanCut(board, pose, &a, &b)) continue;
    // Held so that the laser meets it at a usable incidence: grazing beams
    // spread the board's returns apart and into mixed ranges.
    const Eigen::Vector3d mid3 = 0.5 * (a + b);
    if (std::abs(pose.linear().col(2).dot(mid3.normalized())) < std::cos(kMaxIncidence)) continue;
    CalibrationBoard out;
    out.board_in_lidar = pose;
    const Eigen::Vector2d mid = 0.5 * (a + b).head<2>();
    out.bearing = std::atan2(mid.y(), mid.x());
    out.scene.walls.push_back({a.head<2>(), b.head<2>()});
    return out;
  }
  return Status::FailedPrecondition(
      "no board pose found that both sensors see (board too large for the camera's view?)");
}

}  // namespace palletdock
