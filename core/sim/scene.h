#ifndef PALLETDOCK_CORE_SIM_SCENE_H_
#define PALLETDOCK_CORE_SIM_SCENE_H_

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "core/common/status.h"
#include "core/geometry/pose2d.h"
#include "core/geometry/ray_cast.h"
#include "core/geometry/segment2d.h"
#include "core/model/pallet_model.h"

namespace palletdock {

// A pallet standing in the scene: its model and the pose of its pallet frame.
struct ScenePallet {
  PalletModel model;
  Pose2d pose;
};

// A rectangular box: the pose of its centre (x along its first side) and its
// extents along its own x and y.
struct SceneBox {
  Pose2d pose;
  double size_x = 0.0;
  double size_y = 0.0;

  // Corners counter-clockwise, in the scene frame.
  std::vector<Eigen::Vector2d> Corners() const;
};

// A vertical pipe or column, a circle in the scan plane.
struct ScenePipe {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double radius = 0.0;
};

// A thin wall, a line segment seen from both sides.
struct SceneWall {
  Eigen::Vector2d a = Eigen::Vector2d::Zero();
  Eigen::Vector2d b = Eigen::Vector2d::Zero();
};

struct Circle2d {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double radius = 0.0;
};

// The nearest surface along a ray and which solid it belongs to.
struct RayHit {
  double range = 0.0;
  int solid = 0;
};

// Every solid outline of a scene as the ray caster sees it. Each pallet
// block, box, pipe and wall is one solid; a beam whose footprint touches
// two solids can straddle a depth edge, one touching two faces of a single
// convex solid cannot.
struct SceneOutlines {
  std::vector<Segment2d> segments;
  std::vector<int> segment_solids;  // solid of segments[i]
  std::vector<Circle2d> circles;
  std::vector<int> circle_solids;  // solid of circles[i]
  int solid_count = 0;

  // A run of segments [begin, end) inside a bounding circle. Most beams of a
  // scan miss most objects; one circle test then stands for the object's
  // segments (a pallet has 36), which makes the footprint caster several
  // times faster. Segments outside every group are tested one by one.
  struct SegmentGroup {
    Circle2d bound;
    int begin = 0;
    int end = 0;
  };
  std::vector<SegmentGroup> groups;  // disjoint, in order, may be empty

  // The first surface the ray meets, if any.
  std::optional<RayHit> Cast(const Ray2d& ray) const;
};

// A static planar world in one frame (the LIDAR frame when the scanner sits
// at its origin): what the simulator casts its beams against.
struct Scene {
  std::vector<ScenePallet> pallets;
  std::vector<SceneBox> boxes;
  std::vector<ScenePipe> pipes;
  std::vector<SceneWall> walls;

  // Checks every object's numbers (finite, positive sizes); errors name the
  // field ("boxes[1].size_x: ..."). Overlaps are allowed: the ray caster
  // sees the union.
  Status Validate() const;

  // All solid outlines, with outward normals on closed solids.
  SceneOutlines Outlines() const;
};

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_SIM_SCENE_H_
