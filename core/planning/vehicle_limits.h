#ifndef PALLETDOCK_CORE_PLANNING_VEHICLE_LIMITS_H_
#define PALLETDOCK_CORE_PLANNING_VEHICLE_LIMITS_H_

#include <string>

#include "core/common/option_range.h"
#include "core/common/status.h"
#include "core/planning/curvature_segment.h"
#include "core/planning/path.h"

namespace palletdock {

// What the vehicle can steer. Curvature is bounded by the steering geometry;
// its rate along the path by how fast the steering can move per metre
// travelled (the dynamic compatibility the paper's PC-Sliding mentions).
struct VehicleLimits {
  double max_curvature = 3.0;        // 1/m (turning radius 0.33 m)
  double max_curvature_rate = 10.0;  // 1/m^2
  static constexpr OptionRange kMaxCurvatureRange = OptionRange::Above(0, "1/m");
  static constexpr OptionRange kMaxCurvatureRateRange = OptionRange::Above(0, "1/m^2");
  // How messages about an exceeded limit name it: where its user sets it (a
  // command's flag, a server's config key, a request's field), so that the
  // message is not rewritten afterwards. String literals: the struct stays a
  // cheap value.
  const char* max_curvature_name = "limits.max_curvature";
  const char* max_curvature_rate_name = "limits.max_curvature_rate";

  bool IsValid(std::string* error) const;
};

// The largest |kappa| and |dkappa/ds| on a segment, exactly (from the roots of
// the derivatives), and where they occur.
struct CurvatureExtrema {
  double max_abs_curvature = 0.0;
  double curvature_at_s = 0.0;
  double max_abs_rate = 0.0;
  double rate_at_s = 0.0;
};
CurvatureExtrema FindCurvatureExtrema(const CurvatureSegment& segment);

// Ok when every segment keeps within the limits; otherwise FailedPrecondition
// whose message names the limit, the value reached and the arc length there.
Status CheckVehicleLimits(const Path& path, const VehicleLimits& limits);

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_PLANNING_VEHICLE_LIMITS_H_
