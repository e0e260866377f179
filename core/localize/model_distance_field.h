#ifndef PALLETDOCK_CORE_LOCALIZE_MODEL_DISTANCE_FIELD_H_
#define PALLETDOCK_CORE_LOCALIZE_MODEL_DISTANCE_FIELD_H_

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <functional>
#include <memory>
#include <vector>

#include "core/model/pallet_model.h"

namespace palletdock {

// Distances to a pallet model's faces, precomputed on a grid in the pallet
// frame so that the energy of eq. (1) costs a few loads per point instead of
// a distance to every segment.
//
// There is one field per face orientation (front, back, right, left). A laser
// point can only lie on a face that looks towards the sensor, so the energy
// takes, per point, the nearest of the faces whose orientation the sensor can
// see: this removes the false optima where the front faces' points are
// matched to back faces (part of the paper's case C).
class ModelDistanceField {
 public:
  enum Orientation { kFront = 0, kBack = 1, kRight = 2, kLeft = 3 };

  // `resolution` is the grid step; `margin` how far around the model the grid
  // reaches. Beyond the grid the distance is taken as `margin`.
  ModelDistanceField(const PalletModel& model, double resolution, double margin);

  // The same, built row by row asking `cancelled` between rows (a client's
  // large model takes long to build): null when it said stop.
  static std::shared_ptr<const ModelDistanceField> Build(const PalletModel& model,
                                                         double resolution, double margin,
                                                         const std::function<bool()>& cancelled);

  // Bytes of the grids a field of `model` needs, without building it.
  static size_t BytesFor(const PalletModel& model, double resolution, double margin);
  size_t bytes() const;

  // Distance from `p` (pallet frame) to the nearest face of one orientation,
  // bilinearly interpolated. `margin` outside the grid. Inline: the energy
  // calls it for every point of every trial pose.
  double Distance(Orientation orientation, double x, double y) const {
    const double u = (x - origin_x_) * inv_resolution_;
    const double v = (y - origin_y_) * inv_resolution_;
    if (!(u >= 0.0 && v >= 0.0 && u < cols_ - 1 && v < rows_ - 1)) return margin_;
    const int c = static_cast<int>(u);
    const int r = static_cast<int>(v);
    const double fu = u - c, fv = v - r;
    const float* f = fields_[orientation].data() + static_cast<size_t>(r) * cols_ + c;
    const double top = f[0] + fu * (f[1] - f[0]);
    const double bottom = f[cols_] + fu * (f[cols_ + 1] - f[cols_]);
    return top + fv * (bottom - top);
  }
  double Distance(Orientation orientation, const Eigen::Vector2d& p) const {
    return Distance(orientation, p.x(), p.y());
  }

  // Distance from (x, y) (pallet frame) to the nearest face visible from a
  // sensor at (sx, sy) (pallet frame): a face of outward normal n at p is
  // seen only when n . (sensor - p) > 0.
  double VisibleDistance(double x, double y, double sx, double sy) const {
    const Orientation along_x = sx < x ? kFront : kBack;
    const Orientation along_y = sy < y ? kRight : kLeft;
    const double dx = Distance(along_x, x, y);
    const double dy = Distance(along_y, x, y);
    return dx < dy ? dx : dy;
  }
  double VisibleDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& sensor) const {
    return VisibleDistance(p.x(), p.y(), sensor.x(), sensor.y());
  }

  double margin() const { return margin_; }
  double resolution() const { return resolution_; }
  // The farthest a point of the grid lies from the pallet frame's origin:
  // beyond it every point is at `margin` from the model, whatever the pose.
  double Reach() const;

 private:
  ModelDistanceField(const PalletModel& model, double resolution, double margin,
                     const std::function<bool()>& cancelled, bool* complete);

  double resolution_;
  double inv_resolution_;
  double margin_;
  double origin_x_;
  double origin_y_;
  int cols_;
  int rows_;
  std::array<std::vector<float>, 4> fields_;
};

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_LOCALIZE_MODEL_DISTANCE_FIELD_H_
