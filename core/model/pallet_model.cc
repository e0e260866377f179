#include "core/model/pallet_model.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/geometry/angle.h"

namespace palletdock {
namespace {

// Front faces must sit at x = 0 within this, so the pallet frame's origin is
// where docs/formats.md puts it.
constexpr double kFrontFaceTolerance = 1e-3;

std::string BlockField(size_t i, const char* field) {
  return "blocks[" + std::to_string(i) + "]." + field;
}

}  // namespace

StatusOr<PalletModel> PalletModel::Create(std::string name, bool symmetric_half_turn,
                                          std::vector<PalletBlock> blocks,
                                          std::vector<EntryFace> entry_faces) {
  if (name.empty()) return Status::InvalidArgument("name: must not be empty");
  if (entry_faces.empty())
    return Status::InvalidArgument("entry_faces: a model needs at least one face a fork enters");
  for (size_t i = 0; i < entry_faces.size(); ++i) {
    for (size_t j = 0; j < i; ++j) {
      if (entry_faces[i] == entry_faces[j])
        return Status::InvalidArgument("entry_faces[" + std::to_string(i) + "]: '" +
                                       std::string(EntryFaceName(entry_faces[i])) +
                                       "' given twice");
    }
  }
  if (blocks.empty()) return Status::InvalidArgument("blocks: a model needs at least one block");
  for (size_t i = 0; i < blocks.size(); ++i) {
    const PalletBlock& b = blocks[i];
    if (!std::isfinite(b.x)) return Status::InvalidArgument(BlockField(i, "x") + ": not finite");
    if (!std::isfinite(b.y)) return Status::InvalidArgument(BlockField(i, "y") + ": not finite");
    if (!(b.depth > 0.0 && b.depth < 10.0))
      return Status::InvalidArgument(BlockField(i, "depth") + ": must be in (0, 10) m");
    if (!(b.width > 0.0 && b.width < 10.0))
      return Status::InvalidArgument(BlockField(i, "width") + ": must be in (0, 10) m");
    if (std::abs(b.x) > 10.0 || std::abs(b.y) > 10.0)
      return Status::InvalidArgument(BlockField(i, "x/y") + ": block centre beyond 10 m");
    for (size_t j = 0; j < i; ++j) {
      const PalletBlock& o = blocks[j];
      const bool overlap_x = std::abs(b.x - o.x) < 0.5 * (b.depth + o.depth) - 1e-9;
      const bool overlap_y = std::abs(b.y - o.y) < 0.5 * (b.width + o.width) - 1e-9;
      if (overlap_x && overlap_y) {
        return Status::InvalidArgument("blocks[" + std::to_string(i) + "] overlaps blocks[" +
                                       std::to_string(j) + "]");
      }
    }
  }

  PalletModel model;
  model.name_ = std::move(name);
  model.symmetric_half_turn_ = symmetric_half_turn;
  model.blocks_ = std::move(blocks);
  model.entry_faces_ = std::move(entry_faces);
  model.min_x_ = model.min_y_ = std::numeric_limits<double>::infinity();
  model.max_x_ = model.max_y_ = -std::numeric_limits<double>::infinity();
  for (const PalletBlock& b : model.blocks_) {
    const double x0 = b.x - 0.5 * b.depth, x1 = b.x + 0.5 * b.depth;
    const double y0 = b.y - 0.5 * b.width, y1 = b.y + 0.5 * b.width;
    model.min_x_ = std::min(model.min_x_, x0);
    model.max_x_ = std::max(model.max_x_, x1);
    model.min_y_ = std::min(model.min_y_, y0);
    model.max_y_ = std::max(model.max_y_, y1);
    const Eigen::Vector2d p00(x0, y0), p10(x1, y0), p11(x1, y1), p01(x0, y1);
    model.segments_.push_back({p01, p00, -Eigen::Vector2d::UnitX()});  // front
    model.segments_.push_back({p10, p11, Eigen::Vector2d::UnitX()});   // back
    model.segments_.push_back({p00, p10, -Eigen::Vector2d::UnitY()});  // right
    model.segments_.push_back({p11, p01, Eigen::Vector2d::UnitY()});   // left
  }
  if (std::abs(model.min_x_) > kFrontFaceTolerance) {
    return Status::InvalidArgument(
        "blocks: the front face must be at x = 0 (pallet frame of docs/formats.md), found x = " +
        std::to_string(model.min_x_));
  }
  return model;
}

bool PalletModel::HasEntryFace(EntryFace face) const {
  return std::find(entry_faces_.begin(), entry_faces_.end(), face) != entry_faces_.end();
}

Pose2d PalletModel::EntryFrame(EntryFace face) const {
  if (face == EntryFace::kShort) return Pose2d{0.0, 0.5 * (min_y_ + max_y_), 0.0};
  return Pose2d{0.5 * (min_x_ + max_x_), min_y_, 0.5 * kPi};
}

PalletModel PalletModel::FaceView(EntryFace face) const {
  const Pose2d frame = EntryFrame(face);
  const bool across = face == EntryFace::kLong;
  std::vector<PalletBlock> blocks;
  blocks.reserve(blocks_.size());
  for (const PalletBlock& b : blocks_) {
    const Eigen::Vector2d c = frame.InverseTransform({b.x, b.y});
    blocks.push_back({c.x(), c.y(), across ? b.width : b.depth, across ? b.depth : b.width});
  }
  // Valid by construction: the same blocks, turned a quarter turn at most.
  StatusOr<PalletModel> view =
      Create(name_, symmetric_half_turn_, std::move(blocks), {EntryFace::kShort});
  return view.ok() ? std::move(view).value() : *this;
}

double PalletModel::BoundingRadius() const {
  double r = 0.0;
  for (const double x : {min_x_, max_x_}) {
    for (const double y : {min_y_, max_y_}) r = std::max(r, std::hypot(x, y));
  }
  return r;
}

Pose2d PalletModel::EquivalentPose(const Pose2d& pose) const {
  if (!symmetric_half_turn_) return pose;
  // Half-turn about the footprint centre maps the front face onto the back face.
  return Compose(pose, Pose2d{min_x_ + max_x_, min_y_ + max_y_, kPi});
}

Pose2d PalletModel::CanonicalPose(const Pose2d& pose, const Eigen::Vector2d& sensor) const {
  if (!symmetric_half_turn_) return pose;
  const Pose2d other = EquivalentPose(pose);
  const double d_pose = (pose.Translation() - sensor).norm();
  const double d_other = (other.Translation() - sensor).norm();
  return d_other < d_pose ? other : pose;
}

std::vector<Segment2d> PalletModel::SegmentsAt(const Pose2d& pose) const {
  std::vector<Segment2d> out;
  out.reserve(segments_.size());
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  for (const Segment2d& seg : segments_) {
    out.push_back(
        {pose.Transform(seg.a),
         pose.Transform(seg.b),
         {c * seg.normal.x() - s * seg.normal.y(), s * seg.normal.x() + c * seg.normal.y()}});
  }
  return out;
}

}  // namespace palletdock
