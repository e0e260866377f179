#include "core/sim/camera_renderer.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "core/common/option_checks.h"

namespace palletdock {

namespace {

constexpr int kTile = 16;  // rays per tile side
constexpr double kInfinity = std::numeric_limits<double>::infinity();
// Corners nearer the camera plane than this make a primitive's projection
// unbounded: it is then tested in every tile.
constexpr double kMinDepth = 0.05;
// EPAL heights (EN 13698-1): bottom boards 22 mm, blocks 78 mm, stringer
// boards 22 mm, deck boards 22 mm; 144 mm in all.
constexpr double kBottomTop = 0.022, kBlockTop = 0.100, kStringerTop = 0.122, kDeckTop = 0.144;
constexpr int kDeckBoards = 5;
constexpr double kDeckBoardWidth = 0.10;
constexpr double kWallThickness = 0.02;
// Wood grain: stripes across the board's width, lightly wavy along it.
constexpr double kGrainDepth = 0.07;
constexpr double kGrainFrequency = 35.0;  // stripes per metre

}  // namespace

// One solid the rays can hit. Boxes and cylinders stand upright in the LIDAR
// frame; a board is a rectangle of any pose with a chessboard on it.
struct CameraRenderer::Primitive {
  enum class Kind { kBox, kCylinder, kBoard } kind = Kind::kBox;
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double cos_yaw = 1.0, sin_yaw = 0.0;
  double half_x = 0.0, half_y = 0.0, radius = 0.0;
  double z0 = 0.0, z1 = 0.0;
  Eigen::Isometry3d board_pose = Eigen::Isometry3d::Identity();
  ChessboardSpec board;
  Eigen::Vector3d colour = Eigen::Vector3d::Constant(0.5);
  PixelLabel label = PixelLabel::kBox;
  bool wood = false;
  double grain_phase = 0.0;

  // Corners of the bounding box, LIDAR frame.
  std::vector<Eigen::Vector3d> Corners() const {
    std::vector<Eigen::Vector3d> corners;
    if (kind == Kind::kBoard) {
      for (double x : {board.min_x(), board.max_x()}) {
        for (double y : {board.min_y(), board.max_y()})
          corners.push_back(board_pose * Eigen::Vector3d(x, y, 0.0));
      }
      return corners;
    }
    const double hx = kind == Kind::kCylinder ? radius : half_x;
    const double hy = kind == Kind::kCylinder ? radius : half_y;
    for (double sx : {-1.0, 1.0}) {
      for (double sy : {-1.0, 1.0}) {
        const Eigen::Vector2d p = center + Eigen::Vector2d(cos_yaw * sx * hx - sin_yaw * sy * hy,
                                                           sin_yaw * sx * hx + cos_yaw * sy * hy);
        for (double z : {z0, z1}) corners.emplace_back(p.x(), p.y(), z);
      }
    }
    return corners;
  }

  // Distance along the ray to the first hit beyond 0, with the surface
  // normal and the hit's coordinates on the surface (for textures).
  bool Intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double* t,
                 Eigen::Vector3d* normal, Eigen::Vector2d* surface) const {
    if (kind == Kind::kBoard) {
      const Eigen::Vector3d n = board_pose.linear().col(2);
      const double denom = n.dot(d);
      if (std::abs(denom) < 1e-12) return false;
      const double hit = n.dot(board_pose.translation() - o) / denom;
      if (hit <= 0.0) return false;
      const Eigen::Vector3d local = board_pose.inverse() * (o + hit * d);
      if (local.x() < board.min_x() || local.x() > board.max_x() || local.y() < board.min_y() ||
          local.y() > board.max_y())
        return false;
      *t = hit;
      *normal = denom < 0.0 ? n : -n;
      *surface = local.head<2>();
      return true;
    }
    // Into the primitive's own upright frame.
    const Eigen::Vector2d rel = o.head<2>() - center;
    const Eigen::Vector2d lo(cos_yaw * rel.x() + sin_yaw * rel.y(),
                             -sin_yaw * rel.x() + cos_yaw * rel.y());
    const Eigen::Vector2d ld(cos_yaw * d.x() + sin_yaw * d.y(), -sin_yaw * d.x() + cos_yaw * d.y());
    double t_near = -kInfinity, t_far = kInfinity;
    int axis = -1;
    double sign = 0.0;
    auto slab = [&](double origin, double dir, double lo_bound, double hi_bound, int a) {
      if (std::abs(dir) < 1e-15) return origin >= lo_bound && origin <= hi_bound;
      double t1 = (lo_bound - origin) / dir, t2 = (hi_bound - origin) / dir;
      double s = -1.0;
      if (t1 > t2) {
        std::swap(t1, t2);
        s = 1.0;
      }
      if (t1 > t_near) {
        t_near = t1;
        axis = a;
        sign = s;
      }
      t_far = std::min(t_far, t2);
      return t_near <= t_far;
    };
    if (kind == Kind::kCylinder) {
      const double a = ld.squaredNorm(), b = lo.dot(ld), c = lo.squaredNorm() - radius * radius;
      const double disc = b * b - a * c;
      if (a < 1e-15 || disc < 0.0) return false;
      const double root = std::sqrt(disc);
      t_near = (-b - root) / a;
      t_far = (-b + root) / a;
      axis = 0;
      if (!slab(o.z(), d.z(), z0, z1, 2)) return false;
      if (t_near <= 0.0) return false;
      *t = t_near;
      if (axis == 2) {
        *normal = Eigen::Vector3d(0.0, 0.0, sign);
      } else {
        const Eigen::Vector2d p = lo + t_near * ld;
        const Eigen::Vector2d n(cos_yaw * p.x() - sin_yaw * p.y(),
                                sin_yaw * p.x() + cos_yaw * p.y());
        *normal = Eigen::Vector3d(n.x(), n.y(), 0.0).normalized();
      }
      const Eigen::Vector2d p = lo + t_near * ld;
      *surface = Eigen::Vector2d(std::atan2(p.y(), p.x()) * radius, o.z() + t_near * d.z());
      return true;
    }
    if (!slab(lo.x(), ld.x(), -half_x, half_x, 0) || !slab(lo.y(), ld.y(), -half_y, half_y, 1) ||
        !slab(o.z(), d.z(), z0, z1, 2))
      return false;
    if (t_near <= 0.0) return false;
    *t = t_near;
    Eigen::Vector3d n_local = Eigen::Vector3d::Zero();
    n_local[axis] = sign;
    *normal = Eigen::Vector3d(cos_yaw * n_local.x() - sin_yaw * n_local.y(),
                              sin_yaw * n_local.x() + cos_yaw * n_local.y(), n_local.z());
    const Eigen::Vector2d p = lo + t_near * ld;
    // Grain runs along the longer side of the piece of wood.
    *surface = half_x >= half_y
                   ? Eigen::Vector2d(p.x(), p.y() + (axis == 1 ? o.z() + t_near * d.z() : 0.0))
                   : Eigen::Vector2d(p.y(), p.x() + (axis == 0 ? o.z() + t_near * d.z() : 0.0));
    return true;
  }

  // The surface colour at a hit.
  Eigen::Vector3d Albedo(const Eigen::Vector2d& surface) const {
    if (kind == Kind::kBoard) {
      const bool inside = surface.x() >= -board.square && surface.y() >= -board.square &&
                          surface.x() < board.columns * board.square &&
                          surface.y() < board.rows * board.square;
      if (!inside) return Eigen::Vector3d::Constant(0.92);
      const int i = static_cast<int>(std::floor(surface.x() / board.square));
      const int j = static_cast<int>(std::floor(surface.y() / board.square));
      return ((i + j) % 2 == 0) ? Eigen::Vector3d::Constant(0.08) : Eigen::Vector3d::Constant(0.92);
    }
    if (!wood) return colour;
    const double wave =
        std::sin(2.0 * M_PI *
                 (kGrainFrequency * surface.y() + 0.4 * std::sin(4.0 * surface.x() + grain_phase)));
    return colour * (1.0 + kGrainDepth * wave);
  }
};

CameraCalibration SimulatedForkliftCamera() {
  CameraCalibration c;
  c.image_width = 640;
  c.image_height = 480;
  c.camera_matrix << 330.0, 0.0, 320.0, 0.0, 330.0, 240.0, 0.0, 0.0, 1.0;
  c.dist_coeffs = {-0.12, 0.02, 0.0, 0.0, 0.0};
  const double pitch = 8.0 * M_PI / 180.0;
  const Eigen::Vector3d forward(std::cos(pitch), 0.0, -std::sin(pitch));
  const Eigen::Vector3d right(0.0, -1.0, 0.0);
  const Eigen::Vector3d down = forward.cross(right);
  c.rotation.row(0) = right;
  c.rotation.row(1) = down;
  c.rotation.row(2) = forward;
  const Eigen::Vector3d centre(-0.05, 0.0, 0.30);
  c.translation = -c.rotation * centre;
  return c;
}

bool Lighting::IsValid(std::string* error) const {
  if (!(std::isfinite(brightness) && brightness > 0.0 && brightness <= 10.0))
    return OptionError(error, "brightness: must be in (0, 10]");
  if (!(std::isfinite(colour_temperature) && std::abs(colour_temperature) <= 2.0))
    return OptionError(error, "colour_temperature: must be in [-2, 2]");
  if (!light_direction.allFinite() || light_direction.norm() < 1e-9)
    return OptionError(error, "light_direction: must be a finite non-zero vector");
  if (!(ambient >= 0.0 && ambient <= 1.0)) return OptionError(error, "ambient: must be in [0, 1]");
  return true;
}

bool CameraRenderOptions::IsValid(std::string* error) const {
  if (!(std::isfinite(lidar_height) && lidar_height > kBottomTop && lidar_height < kBlockTop))
    return OptionError(error,
                       "lidar_height: must be in (0.022, 0.100) so the scan plane cuts the blocks");
  if (supersampling < 1 || supersampling > 8)
    return OptionError(error, "supersampling: must be in [1, 8]");
  if (!(std::isfinite(noise_sigma) && noise_sigma >= 0.0 && noise_sigma <= 50.0))
    return OptionError(error, "noise_sigma: must be in [0, 50]");
  return true;
}

StatusOr<CameraRenderer> CameraRenderer::Create(const CameraCalibration& calibration,
                                                const CameraRenderOptions& options) {
  if (Status s = calibration.Validate(); !s.ok()) return s.WithContext("calibration");
  if (std::string error; !options.IsValid(&error)) return Status::InvalidArgument(error);
  CameraRenderer r;
  r.calibration_ = calibration;
  r.options_ = options;
  const int s = options.supersampling;
  r.width_ = calibration.image_width * s;
  r.height_ = calibration.image_height * s;
  std::vector<cv::Point2d> distorted;
  distorted.reserve(static_cast<size_t>(r.width_) * r.height_);
  for (int v = 0; v < r.height_; ++v) {
    for (int u = 0; u < r.width_; ++u)
      distorted.emplace_back((u + 0.5) / s - 0.5, (v + 0.5) / s - 0.5);
  }
  cv::Mat k;
  cv::eigen2cv(calibration.camera_matrix, k);
  const cv::Mat dist(calibration.dist_coeffs, true);
  std::vector<cv::Point2d> undistorted;
  // Many iterations: the default 5 leave tenths of a pixel in the corners of
  // a wide-angle lens, and the rays must land where projectPoints says.
  cv::undistortPoints(distorted, undistorted, k, dist, cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-10));
  const Eigen::Matrix3d rt = calibration.rotation.transpose();
  r.origin_ = -rt * calibration.translation;
  r.rays_.resize(undistorted.size());
  r.normalized_.resize(undistorted.size());
  for (size_t i = 0; i < undistorted.size(); ++i) {
    r.normalized_[i] = {undistorted[i].x, undistorted[i].y};
    r.rays_[i] = rt * Eigen::Vector3d(undistorted[i].x, undistorted[i].y, 1.0);
  }
  r.tiles_x_ = (r.width_ + kTile - 1) / kTile;
  r.tiles_y_ = (r.height_ + kTile - 1) / kTile;
  r.tile_bounds_.assign(static_cast<size_t>(r.tiles_x_) * r.tiles_y_,
                        Eigen::Vector4d(kInfinity, kInfinity, -kInfinity, -kInfinity));
  for (int v = 0; v < r.height_; ++v) {
    for (int u = 0; u < r.width_; ++u) {
      Eigen::Vector4d& b = r.tile_bounds_[(v / kTile) * r.tiles_x_ + u / kTile];
      const Eigen::Vector2d& n = r.normalized_[static_cast<size_t>(v) * r.width_ + u];
      b[0] = std::min(b[0], n.x());
      b[1] = std::min(b[1], n.y());
      b[2] = std::max(b[2], n.x());
      b[3] = std::max(b[3], n.y());
    }
  }
  return r;
}

StatusOr<RenderedImage> CameraRenderer::Render(const Scene& scene,
                                               const SceneAppearance& appearance,
                                               const Lighting& lighting,
                                               std::uint64_t noise_seed) const {
  if (Status s = scene.Validate(); !s.ok()) return s.WithContext("scene");
  if (std::string error; !lighting.IsValid(&error))
    return Status::InvalidArgument("lighting." + error);
  if (appearance.pallets.size() != scene.pallets.size() ||
      appearance.boxes.size() != scene.boxes.size() ||
      appearance.pipes.size() != scene.pipes.size() ||
      appearance.walls.size() != scene.walls.size())
    return Status::InvalidArgument("appearance: must have one look per scene object");
  const double floor_z = -options_.lidar_height;
  std::vector<Primitive> prims;
  auto upright = [&](const Eigen::Vector2d& c, double yaw, double hx, double hy, double z0,
                     double z1, const Eigen::Vector3d& colour, PixelLabel label, bool wood,
                     double phase) {
    Primitive p;
    p.center = c;
    p.cos_yaw = std::cos(yaw);
    p.sin_yaw = std::sin(yaw);
    p.half_x = hx;
    p.half_y = hy;
    p.z0 = z0;
    p.z1 = z1;
    p.colour = colour;
    p.label = label;
    p.wood = wood;
    p.grain_phase = phase;
    prims.push_back(p);
  };
  for (size_t k = 0; k < scene.pallets.size(); ++k) {
    const ScenePallet& pallet = scene.pallets[k];
    const PalletModel& m = pallet.model;
    const Pose2d& pose = pallet.pose;
    const Eigen::Vector3d& wood = appearance.pallets[k].colour;
    double phase = 1.3 * static_cast<double>(k);
    auto piece = [&](double x0, double x1, double y0, double y1, double z0, double z1) {
      const Eigen::Vector2d c = pose.Transform({0.5 * (x0 + x1), 0.5 * (y0 + y1)});
      upright(c, pose.theta, 0.5 * (x1 - x0), 0.5 * (y1 - y0), floor_z + z0, floor_z + z1, wood,
              PixelLabel::kPallet, true, phase);
      phase += 0.7;
    };
    // Rows and columns of blocks give the bottom and stringer boards.
    std::map<double, double> rows, columns;  // centre -> widest block
    for (const PalletBlock& b : m.blocks()) {
      piece(b.x - 0.5 * b.depth, b.x + 0.5 * b.depth, b.y - 0.5 * b.width, b.y + 0.5 * b.width,
            kBottomTop, kBlockTop);
      rows[b.y] = std::max(rows[b.y], b.width);
      columns[b.x] = std::max(columns[b.x], b.depth);
    }
    for (const auto& [y, w] : rows)
      piece(m.min_x(), m.max_x(), y - 0.5 * w, y + 0.5 * w, 0.0, kBottomTop);
    for (const auto& [x, d] : columns)
      piece(x - 0.5 * d, x + 0.5 * d, m.min_y(), m.max_y(), kBlockTop, kStringerTop);
    for (int i = 0; i < kDeckBoards; ++i) {
      const double y =
          m.min_y() + 0.5 * kDeckBoardWidth + i * (m.Width() - kDeckBoardWidth) / (kDeckBoards - 1);
      piece(m.min_x(), m.max_x(), y - 0.5 * kDeckBoardWidth, y + 0.5 * kDeckBoardWidth,
            kStringerTop, kDeckTop);
    }
  }
  for (size_t k = 0; k < scene.boxes.size(); ++k) {
    const SceneBox& b = scene.boxes[k];
    const ObjectLook& look = appearance.boxes[k];
    upright(b.pose.Translation(), b.pose.theta, 0.5 * b.size_x, 0.5 * b.size_y, floor_z,
            floor_z + look.height, look.colour, PixelLabel::kBox, look.wood_like, 0.3 * k);
  }
  for (size_t k = 0; k < scene.pipes.size(); ++k) {
    Primitive p;
    p.kind = Primitive::Kind::kCylinder;
    p.center = scene.pipes[k].center;
    p.radius = scene.pipes[k].radius;
    p.z0 = floor_z;
    p.z1 = floor_z + appearance.pipes[k].height;
    p.colour = appearance.pipes[k].colour;
    p.label = PixelLabel::kPipe;
    prims.push_back(p);
  }
  for (size_t k = 0; k < scene.walls.size(); ++k) {
    const SceneWall& w = scene.walls[k];
    const Eigen::Vector2d along = w.b - w.a;
    upright(0.5 * (w.a + w.b), std::atan2(along.y(), along.x()), 0.5 * along.norm(),
            0.5 * kWallThickness, floor_z, floor_z + appearance.walls[k].height,
            appearance.walls[k].colour, PixelLabel::kWall, false, 0.0);
  }
  return Rasterize(prims, appearance, lighting, noise_seed);
}

StatusOr<RenderedImage> CameraRenderer::RenderChessboard(const ChessboardSpec& board,
                                                         const Eigen::Isometry3d& board_in_lidar,
                                                         const Lighting& lighting,
                                                         std::uint64_t noise_seed) const {
  if (std::string error; !board.IsValid(&error)) return Status::InvalidArgument("board." + error);
  if (std::string error; !lighting.IsValid(&error))
    return Status::InvalidArgument("lighting." + error);
  if (!board_in_lidar.matrix().allFinite())
    return Status::InvalidArgument("board_in_lidar: must be finite");
  Primitive p;
  p.kind = Primitive::Kind::kBoard;
  p.board = board;
  p.board_pose = board_in_lidar;
  p.label = PixelLabel::kBoard;
  return Rasterize({p}, SceneAppearance(), lighting, noise_seed);
}

RenderedImage CameraRenderer::Rasterize(const std::vector<Primitive>& primitives,
                                        const SceneAppearance& look, const Lighting& lighting,
                                        std::uint64_t noise_seed) const {
  // Which primitives each tile must test.
  std::vector<std::vector<int>> tile_prims(tile_bounds_.size());
  for (size_t k = 0; k < primitives.size(); ++k) {
    Eigen::Vector4d box(kInfinity, kInfinity, -kInfinity, -kInfinity);
    bool bounded = true;
    for (const Eigen::Vector3d& corner : primitives[k].Corners()) {
      const Eigen::Vector3d c = calibration_.rotation * corner + calibration_.translation;
      if (c.z() < kMinDepth) {
        bounded = false;
        break;
      }
      box[0] = std::min(box[0], c.x() / c.z());
      box[1] = std::min(box[1], c.y() / c.z());
      box[2] = std::max(box[2], c.x() / c.z());
      box[3] = std::max(box[3], c.y() / c.z());
    }
    for (size_t t = 0; t < tile_bounds_.size(); ++t) {
      const Eigen::Vector4d& b = tile_bounds_[t];
      if (!bounded || (box[0] <= b[2] && box[2] >= b[0] && box[1] <= b[3] && box[3] >= b[1]))
        tile_prims[t].push_back(static_cast<int>(k));
    }
  }
  const Eigen::Vector3d light = lighting.light_direction.normalized();
  const Eigen::Vector3d gains =
      lighting.brightness * Eigen::Vector3d(1.0 + 0.2 * lighting.colour_temperature, 1.0,
                                            1.0 - 0.2 * lighting.colour_temperature);
  auto shade = [&](const Eigen::Vector3d& albedo, const Eigen::Vector3d& normal) {
    const double lambert = std::max(0.0, normal.dot(light));
    return albedo * (lighting.ambient + (1.0 - lighting.ambient) * lambert);
  };
  const double floor_z = -options_.lidar_height;
  const int s = options_.supersampling;
  const int w = calibration_.image_width, h = calibration_.image_height;
  cv::Mat sum(h, w, CV_32FC3, cv::Scalar::all(0));
  RenderedImage out;
  out.labels = cv::Mat(h, w, CV_8UC1, cv::Scalar(0));
  const int centre = s / 2;
  for (int ty = 0; ty < tiles_y_; ++ty) {
    for (int tx = 0; tx < tiles_x_; ++tx) {
      const std::vector<int>& list = tile_prims[ty * tiles_x_ + tx];
      for (int v = ty * kTile; v < std::min(height_, (ty + 1) * kTile); ++v) {
        for (int u = tx * kTile; u < std::min(width_, (tx + 1) * kTile); ++u) {
          const Eigen::Vector3d& d = rays_[static_cast<size_t>(v) * width_ + u];
          double best = kInfinity;
          int hit = -1;
          Eigen::Vector3d normal, best_normal;
          Eigen::Vector2d surface, best_surface;
          for (int k : list) {
            double t;
            if (primitives[k].Intersect(origin_, d, &t, &normal, &surface) && t < best) {
              best = t;
              hit = k;
              best_normal = normal;
              best_surface = surface;
            }
          }
          Eigen::Vector3d colour;
          PixelLabel label;
          const double t_floor = d.z() < 0.0 ? (floor_z - origin_.z()) / d.z() : kInfinity;
          if (hit >= 0 && best < t_floor) {
            colour = shade(primitives[hit].Albedo(best_surface), best_normal);
            label = primitives[hit].label;
          } else if (t_floor < kInfinity) {
            colour = shade(look.floor_colour, Eigen::Vector3d::UnitZ());
            label = PixelLabel::kFloor;
          } else {
            colour = look.background_colour * lighting.ambient;
            label = PixelLabel::kBackground;
          }
          colour = colour.cwiseProduct(gains) * (255.0 / (s * s));
          cv::Vec3f& px = sum.at<cv::Vec3f>(v / s, u / s);
          // OpenCV's channel order is BGR.
          px[0] += static_cast<float>(colour.z());
          px[1] += static_cast<float>(colour.y());
          px[2] += static_cast<float>(colour.x());
          if (v % s == centre && u % s == centre)
            out.labels.at<std::uint8_t>(v / s, u / s) = static_cast<std::uint8_t>(label);
        }
      }
    }
  }
  if (options_.noise_sigma > 0.0) {
    cv::Mat noise(h, w, CV_32FC3);
    cv::RNG rng(noise_seed);
    rng.fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(options_.noise_sigma));
    sum += noise;
  }
  sum.convertTo(out.bgr, CV_8UC3);
  return out;
}

}  // namespace palletdock
