#include "core/planning/vehicle_limits.h"

#include <cmath>
#include <cstdio>

#include "core/common/option_range.h"

namespace palletdock {
namespace {

// NaN counts as infinitely large, so a broken segment never passes.
void Consider(double s, double value, double* best, double* best_s) {
  if (!(std::abs(value) <= *best)) {
    *best = std::isnan(value) ? HUGE_VAL : std::abs(value);
    *best_s = s;
  }
}

}  // namespace

bool VehicleLimits::IsValid(std::string* error) const {
  return CheckOptionRange("limits.max_curvature", max_curvature, kMaxCurvatureRange, error) &&
         CheckOptionRange("limits.max_curvature_rate", max_curvature_rate, kMaxCurvatureRateRange,
                          error);
}

CurvatureExtrema FindCurvatureExtrema(const CurvatureSegment& seg) {
  CurvatureExtrema e;
  const double length = seg.length;
  e.max_abs_curvature = -1.0;
  e.max_abs_rate = -1.0;
  for (double s : {0.0, length}) {
    Consider(s, seg.Curvature(s), &e.max_abs_curvature, &e.curvature_at_s);
    Consider(s, seg.CurvatureRate(s), &e.max_abs_rate, &e.rate_at_s);
  }
  // Interior extrema of kappa: roots of b + 2 c s + 3 d s^2.
  const double qa = 3.0 * seg.d, qb = 2.0 * seg.c, qc = seg.b;
  if (qa != 0.0) {
    const double disc = qb * qb - 4.0 * qa * qc;
    if (disc >= 0.0) {
      const double root = std::sqrt(disc);
      for (double s : {(-qb + root) / (2.0 * qa), (-qb - root) / (2.0 * qa)}) {
        if (s > 0.0 && s < length)
          Consider(s, seg.Curvature(s), &e.max_abs_curvature, &e.curvature_at_s);
      }
    }
    // Interior extremum of the rate: root of 2 c + 6 d s.
    const double s = -seg.c / (3.0 * seg.d);
    if (s > 0.0 && s < length) Consider(s, seg.CurvatureRate(s), &e.max_abs_rate, &e.rate_at_s);
  } else if (qb != 0.0) {
    const double s = -qc / qb;
    if (s > 0.0 && s < length)
      Consider(s, seg.Curvature(s), &e.max_abs_curvature, &e.curvature_at_s);
  }
  return e;
}

Status CheckVehicleLimits(const Path& path, const VehicleLimits& limits) {
  double s0 = 0.0;
  char buffer[320];  // the names are at most ~120 characters
  for (const CurvatureSegment& segment : path.segments()) {
    const CurvatureExtrema e = FindCurvatureExtrema(segment);
    if (!(e.max_abs_curvature <= limits.max_curvature)) {
      std::snprintf(buffer, sizeof(buffer),
                    "infeasible: |kappa| reaches %.4g 1/m at s = %.3f m, above "
                    "%s %.4g 1/m",
                    e.max_abs_curvature, s0 + e.curvature_at_s, limits.max_curvature_name,
                    limits.max_curvature);
      return Status::FailedPrecondition(buffer);
    }
    if (!(e.max_abs_rate <= limits.max_curvature_rate)) {
      std::snprintf(buffer, sizeof(buffer),
                    "infeasible: |dkappa/ds| reaches %.4g 1/m^2 at s = %.3f m, above "
                    "%s %.4g 1/m^2",
                    e.max_abs_rate, s0 + e.rate_at_s, limits.max_curvature_rate_name,
                    limits.max_curvature_rate);
      return Status::FailedPrecondition(buffer);
    }
    s0 += segment.length;
  }
  return Status::Ok();
}

}  // namespace palletdock
