#include "core/localize/model_distance_field.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/geometry/segment2d.h"

namespace palletdock {
namespace {

ModelDistanceField::Orientation OrientationOf(const Segment2d& s) {
  if (s.normal.x() < -0.5) return ModelDistanceField::kFront;
  if (s.normal.x() > 0.5) return ModelDistanceField::kBack;
  if (s.normal.y() < -0.5) return ModelDistanceField::kRight;
  return ModelDistanceField::kLeft;
}

int GridCells(double extent, double margin, double resolution) {
  return static_cast<int>(std::ceil((extent + 2.0 * margin) / resolution)) + 1;
}

}  // namespace

size_t ModelDistanceField::BytesFor(const PalletModel& model, double resolution, double margin) {
  return 4 * sizeof(float) * static_cast<size_t>(GridCells(model.Depth(), margin, resolution)) *
         static_cast<size_t>(GridCells(model.Width(), margin, resolution));
}

size_t ModelDistanceField::bytes() const {
  return 4 * sizeof(float) * static_cast<size_t>(rows_) * static_cast<size_t>(cols_);
}

std::shared_ptr<const ModelDistanceField> ModelDistanceField::Build(
    const PalletModel& model, double resolution, double margin,
    const std::function<bool()>& cancelled) {
  bool complete = false;
  std::shared_ptr<const ModelDistanceField> field(
      new ModelDistanceField(model, resolution, margin, cancelled, &complete));
  return complete ? field : nullptr;
}

ModelDistanceField::ModelDistanceField(const PalletModel& model, double resolution, double margin)
    : ModelDistanceField(model, resolution, margin, nullptr, nullptr) {}

ModelDistanceField::ModelDistanceField(const PalletModel& model, double resolution, double margin,
                                       const std::function<bool()>& cancelled, bool* complete)
    : resolution_(resolution), inv_resolution_(1.0 / resolution), margin_(margin) {
  origin_x_ = model.min_x() - margin;
  origin_y_ = model.min_y() - margin;
  cols_ = GridCells(model.Depth(), margin, resolution);
  rows_ = GridCells(model.Width(), margin, resolution);
  std::array<std::vector<Segment2d>, 4> by_orientation;
  for (const Segment2d& s : model.segments()) by_orientation[OrientationOf(s)].push_back(s);
  for (int o = 0; o < 4; ++o) {
    std::vector<float>& field = fields_[o];
    field.resize(static_cast<size_t>(rows_) * cols_);
    for (int r = 0; r < rows_; ++r) {
      if (cancelled && cancelled()) {
        for (std::vector<float>& f : fields_) f = {};  // a stopped build keeps no memory
        return;
      }
      for (int c = 0; c < cols_; ++c) {
        const Eigen::Vector2d p(origin_x_ + c * resolution_, origin_y_ + r * resolution_);
        double best = margin_;
        for (const Segment2d& s : by_orientation[o]) best = std::min(best, DistanceToSegment(p, s));
        field[static_cast<size_t>(r) * cols_ + c] = static_cast<float>(best);
      }
    }
  }
  if (complete != nullptr) *complete = true;
}

double ModelDistanceField::Reach() const {
  double reach = 0.0;
  for (const double x : {origin_x_, origin_x_ + (cols_ - 1) * resolution_})
    for (const double y : {origin_y_, origin_y_ + (rows_ - 1) * resolution_})
      reach = std::max(reach, std::hypot(x, y));
  return reach;
}

}  // namespace palletdock
