#include "core/planning/velocity_profile.h"

#include <algorithm>
#include <cmath>

#include "core/common/option_checks.h"
#include "core/common/option_range.h"

namespace palletdock {

bool VelocityProfileOptions::IsValid(std::string* error) const {
  using R = OptionRange;
  return CheckOptionRange("velocity.max_speed", max_speed, R::Above(0, "m/s"), error) &&
         CheckOptionRange("velocity.max_acceleration", max_acceleration, R::Above(0, "m/s^2"),
                          error) &&
         CheckOptionRange("velocity.max_deceleration", max_deceleration, R::Above(0, "m/s^2"),
                          error) &&
         CheckOptionRange("velocity.max_lateral_acceleration", max_lateral_acceleration,
                          R::Above(0, "m/s^2"), error) &&
         CheckOptionRange("velocity.max_curvature_change_rate", max_curvature_change_rate,
                          R::Above(0, "1/(m s)"), error) &&
         CheckOptionRange("velocity.approach_speed", approach_speed, R::Above(0, "m/s"), error) &&
         CheckOptionRange("velocity.approach_distance", approach_distance, R::AtLeast(0, "m"),
                          error) &&
         CheckOptionRange("velocity.start_speed", start_speed, R::AtLeast(0, "m/s"), error) &&
         CheckOptionRange("velocity.step", step, R::Above(0, "m"), error);
}

StatusOr<VelocityProfile> VelocityProfile::Compute(const Path& path,
                                                   const VelocityProfileOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) return Status::InvalidArgument(error);
  if (path.empty() || !(path.Length() > 0.0))
    return Status::InvalidArgument("path: empty, no velocity profile");
  const double length = path.Length();
  const int n = std::max(1, static_cast<int>(std::ceil(length / options.step)));
  VelocityProfile profile;
  profile.samples_.resize(n + 1);
  const double ds = length / n;
  // Caps per sample, from the curvature and its rate at that arc length.
  double s0 = 0.0;
  size_t segment = 0;
  for (int i = 0; i <= n; ++i) {
    const double s = i * ds;
    while (segment + 1 < path.segments().size() && s > s0 + path.segments()[segment].length) {
      s0 += path.segments()[segment].length;
      ++segment;
    }
    const CurvatureSegment& seg = path.segments()[segment];
    const double local = std::clamp(s - s0, 0.0, seg.length);
    double cap = options.max_speed;
    const double kappa = std::abs(seg.Curvature(local));
    if (kappa > 0.0) cap = std::min(cap, std::sqrt(options.max_lateral_acceleration / kappa));
    const double rate = std::abs(seg.CurvatureRate(local));
    if (rate > 0.0) cap = std::min(cap, options.max_curvature_change_rate / rate);
    if (length - s <= options.approach_distance) cap = std::min(cap, options.approach_speed);
    profile.samples_[i] = {s, cap};
  }
  profile.samples_[0].speed = std::min(profile.samples_[0].speed, options.start_speed);
  profile.samples_[n].speed = 0.0;
  for (int i = 1; i <= n; ++i) {
    const double reachable =
        std::sqrt(std::pow(profile.samples_[i - 1].speed, 2) + 2.0 * options.max_acceleration * ds);
    profile.samples_[i].speed = std::min(profile.samples_[i].speed, reachable);
  }
  for (int i = n - 1; i >= 0; --i) {
    const double stoppable =
        std::sqrt(std::pow(profile.samples_[i + 1].speed, 2) + 2.0 * options.max_deceleration * ds);
    profile.samples_[i].speed = std::min(profile.samples_[i].speed, stoppable);
  }
  return profile;
}

double VelocityProfile::SpeedAt(double s) const {
  if (samples_.empty() || s >= samples_.back().s) return 0.0;
  if (s <= 0.0) return samples_.front().speed;
  const double ds = samples_[1].s - samples_[0].s;
  const size_t i = std::min(static_cast<size_t>(s / ds), samples_.size() - 2);
  const double t = (s - samples_[i].s) / ds;
  return (1.0 - t) * samples_[i].speed + t * samples_[i + 1].speed;
}

double VelocityProfile::Duration() const {
  double t = 0.0;
  for (size_t i = 1; i < samples_.size(); ++i) {
    const double v = samples_[i - 1].speed + samples_[i].speed;
    if (v > 0.0) t += 2.0 * (samples_[i].s - samples_[i - 1].s) / v;
  }
  return t;
}

}  // namespace palletdock
