#ifndef PALLETDOCK_CORE_PLANNING_POSTURE_H_
#define PALLETDOCK_CORE_PLANNING_POSTURE_H_

#include <cmath>
#include <cstdio>
#include <string>

#include "core/geometry/pose2d.h"

namespace palletdock {

// A pose plus the path curvature there (docs/formats.md): (x, y, theta, kappa),
// kappa in 1/m, positive when turning left. PC-Sliding plans between postures
// rather than poses so that the commanded curvature stays continuous.
struct Posture {
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;
  double kappa = 0.0;

  Pose2d pose() const { return {x, y, theta}; }
  bool IsFinite() const {
    return std::isfinite(x) && std::isfinite(y) && std::isfinite(theta) && std::isfinite(kappa);
  }
  std::string ToString() const {
    char buffer[128];
    std::snprintf(buffer, sizeof(buffer), "(%.4f, %.4f, %.4f, %.4f)", x, y, theta, kappa);
    return buffer;
  }
};

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_PLANNING_POSTURE_H_
