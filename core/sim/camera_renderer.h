#ifndef PALLETDOCK_CORE_SIM_CAMERA_RENDERER_H_
#define PALLETDOCK_CORE_SIM_CAMERA_RENDERER_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/sim/scene.h"
#include "core/sim/scene_appearance.h"
#include "core/vision/camera_calibration.h"
#include "core/vision/chessboard.h"

namespace palletdock {

// The light falling on a rendered scene.
struct Lighting {
  // Gain on every channel: 0.5 and 1.5 are the "+-50 % brightness" cases.
  double brightness = 1.0;
  // Colour-temperature shift as von Kries channel gains (1 + 0.2 t, 1,
  // 1 - 0.2 t): t = +1 is a warm (about 3500 K) light, -1 a cold (about
  // 9000 K) one, 0 the daylight the colours are given in.
  double colour_temperature = 0.0;
  // Towards the main light, in the LIDAR frame (z up); ceiling lamps.
  Eigen::Vector3d light_direction = Eigen::Vector3d(-0.3, 0.4, 1.0);
  // Share of the light that is diffuse, reaching faces the lamp does not.
  double ambient = 0.55;

  // Checks every field; the message names the first bad one.
  bool IsValid(std::string* error) const;
};

// How the renderer turns rays into pixels.
struct CameraRenderOptions {
  // Height of the LIDAR's scan plane above the floor; the plane must cut the
  // pallet's blocks (between its bottom boards at 22 mm and its deck at 100 mm).
  double lidar_height = 0.06;
  // s x s rays per pixel, averaged: 1 for scenes, 3 or more for chessboards
  // whose corners must be found to a tenth of a pixel.
  int supersampling = 1;
  // Standard deviation of the Gaussian sensor noise, 8-bit grey levels.
  double noise_sigma = 1.5;

  // Checks every field; the message names the first bad one.
  bool IsValid(std::string* error) const;
};

// The simulated truck's camera: 640 x 480 with a wide-angle lens (88 deg
// across, mild barrel distortion) so that it covers the scene generator's
// +-45 deg of bearing, 0.30 m above and 0.05 m behind the LIDAR, pitched
// 8 deg down so the floor from 1 m to beyond 5 m is in view.
CameraCalibration SimulatedForkliftCamera();

// What each pixel shows, for labelled samples and tests.
enum class PixelLabel : std::uint8_t {
  kFloor = 0,
  kPallet = 1,
  kBox = 2,
  kPipe = 3,
  kWall = 4,
  kBoard = 5,
  kBackground = 6,
};

struct RenderedImage {
  cv::Mat bgr;     // CV_8UC3, OpenCV's channel order
  cv::Mat labels;  // CV_8UC1, a PixelLabel per pixel (the central ray's)
};

// A pinhole camera with OpenCV's distortion, looking at the same scene the
// LIDAR simulator sees, extruded to 3D: pallets with bottom boards, blocks,
// stringer boards and deck boards of EPAL heights, boxes, pipes and walls of
// their appearance's heights on a floor lamp-lit from above. Pixels are ray
// traced (the distortion exactly, through OpenCV's undistortPoints), so a
// laser point projected with the calibration lands on the surface it hit.
class CameraRenderer {
 public:
  // Precomputes every ray of the calibrated camera. Errors name the field.
  static StatusOr<CameraRenderer> Create(const CameraCalibration& calibration,
                                         const CameraRenderOptions& options = {});

  const CameraCalibration& calibration() const { return calibration_; }
  const CameraRenderOptions& options() const { return options_; }

  // The scene in the LIDAR frame (scan plane z = 0, floor at -lidar_height)
  // under `lighting`; the sensor noise is drawn from `noise_seed`.
  // `appearance` must have one look per object (see DrawAppearance).
  StatusOr<RenderedImage> Render(const Scene& scene, const SceneAppearance& appearance,
                                 const Lighting& lighting, std::uint64_t noise_seed) const;

  // A chessboard (with its white border) whose board frame (see
  // ChessboardSpec) is `board_in_lidar`, before a grey floor and background.
  StatusOr<RenderedImage> RenderChessboard(const ChessboardSpec& board,
                                           const Eigen::Isometry3d& board_in_lidar,
                                           const Lighting& lighting,
                                           std::uint64_t noise_seed) const;

  struct Primitive;

 private:
  CameraRenderer() = default;

  RenderedImage Rasterize(const std::vector<Primitive>& primitives, const SceneAppearance& look,
                          const Lighting& lighting, std::uint64_t noise_seed) const;
  // For each tile, the primitives whose projected bounding box reaches it
  // (every one that reaches behind the camera).
  std::vector<std::vector<int>> PrimitivesPerTile(const std::vector<Primitive>& primitives) const;

  CameraCalibration calibration_;
  CameraRenderOptions options_;
  int width_ = 0, height_ = 0;                        // in rays: image size times supersampling
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();  // camera centre, LIDAR frame
  std::vector<Eigen::Vector3d> rays_;                 // LIDAR-frame directions, row-major
  std::vector<Eigen::Vector2d> normalized_;           // undistorted image coordinates
  // Rays are traced in square tiles; each tile knows the range of its rays'
  // undistorted coordinates, so it tests only primitives that can reach it.
  int tiles_x_ = 0, tiles_y_ = 0;
  std::vector<Eigen::Vector4d> tile_bounds_;  // (min x, min y, max x, max y)
};

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_SIM_CAMERA_RENDERER_H_
