#ifndef PALLETDOCK_CORE_VISION_CAMERA_CALIBRATION_H_
#define PALLETDOCK_CORE_VISION_CAMERA_CALIBRATION_H_

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "core/common/status.h"

namespace palletdock {

// A colour camera and where it sits relative to the LIDAR (docs/formats.md,
// "Camera calibration"): p_camera = rotation * p_lidar + translation, camera
// frame and distortion model as OpenCV's.
struct CameraCalibration {
  int image_width = 0;
  int image_height = 0;
  Eigen::Matrix3d camera_matrix = Eigen::Matrix3d::Identity();
  // OpenCV order (k1, k2, p1, p2[, k3[, k4, k5, k6]]); 0, 4, 5 or 8 entries.
  std::vector<double> dist_coeffs;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  // Optional figures of merit written by the calibration: the intrinsic
  // reprojection RMS (pixels), the extrinsic point-to-plane RMS (metres) and
  // the extrinsics' covariance over (rotation vector, translation), the
  // rotation vector being OpenCV's Rodrigues vector of `rotation`. The fusion
  // filter widens its margin by the covariance when it is present.
  std::optional<double> reprojection_rms;
  std::optional<double> extrinsic_rms;
  std::optional<Eigen::Matrix<double, 6, 6>> extrinsic_covariance;

  // Checks every field (positive size and focal lengths, principal point in
  // the image, finite distortion, a proper rotation, a symmetric positive
  // semi-definite covariance); errors name the field.
  Status Validate() const;
};

// The translation's and rotation's standard deviations implied by the
// covariance, for reports: (rotation radians, translation metres) as the
// square roots of the largest eigenvalue of each 3x3 block.
Eigen::Vector2d ExtrinsicSigmas(const Eigen::Matrix<double, 6, 6>& covariance);

// Pixels of LIDAR-frame points (metres, z up from the scan plane) through the
// calibration, with OpenCV's projection. `in_front[i]` is false for points
// that are not in front of the camera (their pixel is meaningless). When
// `jacobians` is given it receives, per point, d(pixel)/d(rotation vector,
// translation) (2 x 6), for propagating the extrinsics' covariance.
void ProjectLidarPoints(const CameraCalibration& calibration,
                        const std::vector<Eigen::Vector3d>& points,
                        std::vector<Eigen::Vector2d>* pixels, std::vector<bool>* in_front,
                        std::vector<Eigen::Matrix<double, 2, 6>>* jacobians = nullptr);

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_VISION_CAMERA_CALIBRATION_H_
