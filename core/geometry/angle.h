#ifndef PALLETDOCK_CORE_GEOMETRY_ANGLE_H_
#define PALLETDOCK_CORE_GEOMETRY_ANGLE_H_

#include <cmath>

namespace palletdock {

constexpr double kPi = 3.14159265358979323846;

// Normalises an angle to (-pi, pi], the range every frame of docs/formats.md uses.
inline double NormalizeAngle(double angle) {
  // Most angles are in range already; std::remainder returns those unchanged
  // (the quotient rounds to 0) but was a fortieth of a real detection's time.
  if (angle > -kPi && angle <= kPi) return angle;
  double a = std::remainder(angle, 2.0 * kPi);  // in [-pi, pi]
  if (a <= -kPi) a += 2.0 * kPi;
  return a;
}

inline double DegToRad(double deg) { return deg * kPi / 180.0; }
inline double RadToDeg(double rad) { return rad * 180.0 / kPi; }

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_GEOMETRY_ANGLE_H_
