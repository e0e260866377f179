#include "core/sim/scene.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace palletdock {
namespace {

// Scenes are warehouse-sized; anything beyond this is a unit mistake.
constexpr double kMaxCoordinate = 1000.0;

bool FiniteCoordinate(double v) { return std::isfinite(v) && std::abs(v) <= kMaxCoordinate; }

bool FinitePoint(const Eigen::Vector2d& p) {
  return FiniteCoordinate(p.x()) && FiniteCoordinate(p.y());
}

bool FinitePose(const Pose2d& p) {
  return FiniteCoordinate(p.x) && FiniteCoordinate(p.y) && std::isfinite(p.theta);
}

std::string Field(const char* list, size_t i, const char* field) {
  return std::string(list) + "[" + std::to_string(i) + "]." + field;
}

// Adds a closed counter-clockwise polygon as one solid, normals outward.
void AddPolygon(const std::vector<Eigen::Vector2d>& corners, int solid, SceneOutlines* out) {
  for (size_t i = 0; i < corners.size(); ++i) {
    const Eigen::Vector2d& a = corners[i];
    const Eigen::Vector2d& b = corners[(i + 1) % corners.size()];
    const Eigen::Vector2d edge = (b - a).normalized();
    out->segments.push_back({a, b, Eigen::Vector2d(edge.y(), -edge.x())});
    out->segment_solids.push_back(solid);
  }
}

// Whether the ray can meet anything inside `bound` nearer than `best` (in
// units of the ray's direction vector, as the intersections count): a cheap
// conservative test.
bool RayMayMeetCircle(const Ray2d& ray, const Circle2d& bound, double best) {
  const double scale = ray.direction.norm();
  if (!(scale > 0.0)) return true;  // degenerate ray: let the exact tests decide
  const Eigen::Vector2d to_center = bound.center - ray.origin;
  const double along = to_center.dot(ray.direction) / scale;
  if (along + bound.radius < 0.0) return false;           // wholly behind the origin
  if (along - bound.radius > best * scale) return false;  // wholly beyond the best hit
  const double across_squared = to_center.squaredNorm() - along * along;
  return across_squared <= bound.radius * bound.radius;
}

// Groups the segments added since `begin` under one bounding circle (the
// centroid of their end points and the farthest end point from it).
void CloseGroup(int begin, SceneOutlines* out) {
  const int end = static_cast<int>(out->segments.size());
  if (end <= begin) return;
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  for (int i = begin; i < end; ++i) center += out->segments[i].a + out->segments[i].b;
  center /= 2.0 * (end - begin);
  double radius = 0.0;
  for (int i = begin; i < end; ++i) {
    radius = std::max(
        {radius, (out->segments[i].a - center).norm(), (out->segments[i].b - center).norm()});
  }
  // A hair more, so rounding never culls a grazing hit on a corner.
  out->groups.push_back({{center, radius * (1.0 + 1e-9) + 1e-9}, begin, end});
}

}  // namespace

std::vector<Eigen::Vector2d> SceneBox::Corners() const {
  const double hx = 0.5 * size_x, hy = 0.5 * size_y;
  return {pose.Transform({-hx, -hy}), pose.Transform({hx, -hy}), pose.Transform({hx, hy}),
          pose.Transform({-hx, hy})};
}

std::optional<RayHit> SceneOutlines::Cast(const Ray2d& ray) const {
  double best = std::numeric_limits<double>::infinity();
  int solid = -1;
  auto cast_segments = [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      if (const auto t = IntersectSegment(ray, segments[i]); t && *t < best) {
        best = *t;
        solid = segment_solids[i];
      }
    }
  };
  size_t next = 0;  // first segment not yet cast
  for (const SegmentGroup& group : groups) {
    cast_segments(next, static_cast<size_t>(group.begin));
    next = static_cast<size_t>(group.end);
    if (RayMayMeetCircle(ray, group.bound, best))
      cast_segments(static_cast<size_t>(group.begin), next);
  }
  cast_segments(next, segments.size());
  for (size_t i = 0; i < circles.size(); ++i) {
    if (const auto t = IntersectCircle(ray, circles[i].center, circles[i].radius); t && *t < best) {
      best = *t;
      solid = circle_solids[i];
    }
  }
  if (solid < 0) return std::nullopt;
  return RayHit{best, solid};
}

Status Scene::Validate() const {
  for (size_t i = 0; i < pallets.size(); ++i) {
    if (!FinitePose(pallets[i].pose))
      return Status::InvalidArgument(Field("pallets", i, "pose") + ": not finite or beyond 1 km");
  }
  for (size_t i = 0; i < boxes.size(); ++i) {
    const SceneBox& b = boxes[i];
    if (!FinitePose(b.pose))
      return Status::InvalidArgument(Field("boxes", i, "pose") + ": not finite or beyond 1 km");
    if (!(std::isfinite(b.size_x) && b.size_x > 0.0 && b.size_x <= kMaxCoordinate))
      return Status::InvalidArgument(Field("boxes", i, "size_x") + ": must be positive");
    if (!(std::isfinite(b.size_y) && b.size_y > 0.0 && b.size_y <= kMaxCoordinate))
      return Status::InvalidArgument(Field("boxes", i, "size_y") + ": must be positive");
  }
  for (size_t i = 0; i < pipes.size(); ++i) {
    if (!FinitePoint(pipes[i].center))
      return Status::InvalidArgument(Field("pipes", i, "center") + ": not finite or beyond 1 km");
    const double r = pipes[i].radius;
    if (!(std::isfinite(r) && r > 0.0 && r <= kMaxCoordinate))
      return Status::InvalidArgument(Field("pipes", i, "radius") + ": must be positive");
  }
  for (size_t i = 0; i < walls.size(); ++i) {
    if (!FinitePoint(walls[i].a))
      return Status::InvalidArgument(Field("walls", i, "a") + ": not finite or beyond 1 km");
    if (!FinitePoint(walls[i].b))
      return Status::InvalidArgument(Field("walls", i, "b") + ": not finite or beyond 1 km");
    if ((walls[i].b - walls[i].a).norm() <= 0.0)
      return Status::InvalidArgument(Field("walls", i, "b") + ": the wall has zero length");
  }
  return Status::Ok();
}

SceneOutlines Scene::Outlines() const {
  SceneOutlines out;
  int solid = 0;
  for (const ScenePallet& pallet : pallets) {
    // Blocks are separate solids: the gaps between them are the depth edges
    // that make a pallet recognisable (and make mixed pixels).
    const int begin = static_cast<int>(out.segments.size());
    for (const PalletBlock& block : pallet.model.blocks()) {
      const SceneBox box{Compose(pallet.pose, Pose2d{block.x, block.y, 0.0}), block.depth,
                         block.width};
      AddPolygon(box.Corners(), solid++, &out);
    }
    CloseGroup(begin, &out);
  }
  for (const SceneBox& box : boxes) {
    const int begin = static_cast<int>(out.segments.size());
    AddPolygon(box.Corners(), solid++, &out);
    CloseGroup(begin, &out);
  }
  for (const ScenePipe& pipe : pipes) {
    out.circles.push_back({pipe.center, pipe.radius});
    out.circle_solids.push_back(solid++);
  }
  for (const SceneWall& wall : walls) {
    const Eigen::Vector2d edge = (wall.b - wall.a).normalized();
    out.segments.push_back({wall.a, wall.b, Eigen::Vector2d(-edge.y(), edge.x())});
    out.segment_solids.push_back(solid++);
  }
  out.solid_count = solid;
  return out;
}

}  // namespace palletdock
