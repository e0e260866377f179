#ifndef PALLETDOCK_CORE_SIM_CALIBRATION_BOARD_H_
#define PALLETDOCK_CORE_SIM_CALIBRATION_BOARD_H_

#include <Eigen/Geometry>
#include <cstdint>

#include "core/common/status.h"
#include "core/sim/scene.h"
#include "core/vision/camera_calibration.h"
#include "core/vision/chessboard.h"

namespace palletdock {

// A chessboard held where both the camera and the LIDAR see it, for the
// extrinsic calibration.
struct CalibrationBoard {
  Eigen::Isometry3d board_in_lidar = Eigen::Isometry3d::Identity();
  // What the LIDAR sees: the board's cut by the scan plane, as a thin wall.
  Scene scene;
  double bearing = 0.0;  // of the cut's midpoint, radians: where to look in the scan
};

// Draws a board pose from `seed`, standing on or just above the floor
// (`lidar_height` below the scan plane) so the scan plane cuts it near its
// lower edge: 0.7 to 1.4 m ahead (near, so the board fills the wide-angle
// image) within +-20 deg of bearing, turned up to 60 deg about the vertical,
// tilted up to 60 deg and rolled up to 30 deg (widely varied normals
// condition the extrinsics: with 45 / 50 / 20 deg only two calibrations in
// three met 5 mm / 0.2 deg), its whole inner-corner grid at least 20 px
// inside the image, the scan plane cutting at least 0.25 m of it, and the
// laser meeting it at no more than 65 deg of incidence. FailedPrecondition
// if no such pose is found (board too large for the camera's view).
StatusOr<CalibrationBoard> SampleCalibrationBoard(const ChessboardSpec& board,
                                                  const CameraCalibration& camera,
                                                  double lidar_height, std::uint64_t seed);

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_SIM_CALIBRATION_BOARD_H_
