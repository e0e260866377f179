#ifndef PALLETDOCK_CORE_GEOMETRY_POSE2D_H_
#define PALLETDOCK_CORE_GEOMETRY_POSE2D_H_

#include <Eigen/Core>
#include <cmath>
#include <string>

namespace palletdock {

// A planar rigid transform (x, y, theta): the pose of a child frame in a parent
// frame. Transform() maps child coordinates to parent coordinates.
struct Pose2d {
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;

  Eigen::Vector2d Translation() const { return {x, y}; }
  Eigen::Vector2d Transform(const Eigen::Vector2d& p) const;
  Eigen::Vector2d InverseTransform(const Eigen::Vector2d& p) const;
  Pose2d Inverse() const;
  bool IsFinite() const;
  std::string ToString() const;
};

// One pose's transform with its cosine and sine computed once, for loops
// that map many points through the same pose (Pose2d::Transform computes
// them at every call; over a real detection's point loops that was a
// twentieth of its time). The same arithmetic, so the same results.
class PoseTransform {
 public:
  explicit PoseTransform(const Pose2d& pose)
      : x_(pose.x), y_(pose.y), c_(std::cos(pose.theta)), s_(std::sin(pose.theta)) {}
  // As Pose2d::Transform: child coordinates to parent coordinates.
  Eigen::Vector2d Transform(const Eigen::Vector2d& p) const {
    return {x_ + c_ * p.x() - s_ * p.y(), y_ + s_ * p.x() + c_ * p.y()};
  }
  // As Pose2d::InverseTransform.
  Eigen::Vector2d InverseTransform(const Eigen::Vector2d& p) const {
    const double dx = p.x() - x_, dy = p.y() - y_;
    return {c_ * dx + s_ * dy, -s_ * dx + c_ * dy};
  }

 private:
  double x_, y_, c_, s_;
};

// a * b: the pose of b's frame expressed in a's parent frame. Theta normalised.
Pose2d Compose(const Pose2d& a, const Pose2d& b);

// Heading difference normalised to (-pi, pi].
double AngleDifference(double a, double b);

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_GEOMETRY_POSE2D_H_
