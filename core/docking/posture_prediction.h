#ifndef PALLETDOCK_CORE_DOCKING_POSTURE_PREDICTION_H_
#define PALLETDOCK_CORE_DOCKING_POSTURE_PREDICTION_H_

#include <cmath>

#include "core/geometry/angle.h"
#include "core/planning/posture.h"

namespace palletdock {

// `p` driven `distance` along the arc of its own curvature: where a vehicle
// holding its steering gets in that distance (a delayed command takes effect
// there). Exact for a circle; the straight limit is taken to second order.
inline Posture PredictAlongArc(const Posture& p, double distance) {
  Posture q = p;
  const double turn = p.kappa * distance;
  if (std::abs(turn) < 1e-9) {
    q.x += distance * std::cos(p.theta + 0.5 * turn);
    q.y += distance * std::sin(p.theta + 0.5 * turn);
  } else {
    q.x += (std::sin(p.theta + turn) - std::sin(p.theta)) / p.kappa;
    q.y += (std::cos(p.theta) - std::cos(p.theta + turn)) / p.kappa;
  }
  q.theta = NormalizeAngle(p.theta + turn);
  return q;
}

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_DOCKING_POSTURE_PREDICTION_H_
