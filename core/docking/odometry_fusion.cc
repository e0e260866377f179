#include "core/docking/odometry_fusion.h"

#include <cmath>

#include "core/common/option_checks.h"
#include "core/common/option_range.h"
#include "core/geometry/angle.h"

namespace palletdock {
namespace {

// Stamps this close count as equal (a fix stamped with its reading's stamp
// after float round trips).
constexpr double kStampEpsilon = 1e-9;

Pose2d Interpolate(const Pose2d& a, const Pose2d& b, double f) {
  return {a.x + f * (b.x - a.x), a.y + f * (b.y - a.y),
          NormalizeAngle(a.theta + f * AngleDifference(b.theta, a.theta))};
}

}  // namespace

bool OdometryFusionOptions::IsValid(std::string* error) const {
  if (!CheckOptionRange("fusion.position_gain", position_gain, kPositionGainRange, error) ||
      !CheckOptionRange("fusion.heading_gain", heading_gain, kHeadingGainRange, error) ||
      !CheckOptionRange("fusion.drift_gain", drift_gain, kDriftGainRange, error))
    return false;
  if (!(drift_gain < heading_gain))
    return OptionError(error, "fusion.drift_gain: must be in [0, heading_gain)");
  return CheckOptionRange("fusion.max_position_jump", max_position_jump, OptionRange::Above(0, "m"),
                          error) &&
         CheckOptionRange("fusion.max_heading_jump", max_heading_jump, OptionRange::Above(0, "rad"),
                          error) &&
         CheckOptionRange("fusion.history", history, OptionRange::Above(0, "s"), error);
}

OdometryFusion::OdometryFusion(const OdometryFusionOptions& options) : options_(options) {}

void OdometryFusion::AddOdometry(double stamp, const Pose2d& odometry) {
  if (!std::isfinite(stamp) || !odometry.IsFinite()) return;
  if (!history_.empty() && stamp < history_.back().stamp) return;
  if (!first_stamp_) first_stamp_ = stamp;
  if (!history_.empty() && drift_rate_ != 0.0) {
    // The estimated drift turns the estimate about the vehicle's position
    // (as the heading drift of the odometry turns it).
    Pose2d estimate = Compose(correction_, odometry);
    estimate.theta = NormalizeAngle(estimate.theta + drift_rate_ * (stamp - history_.back().stamp));
    correction_ = Compose(estimate, odometry.Inverse());
  }
  if (!history_.empty() && stamp - history_.back().stamp < kStampEpsilon) history_.pop_back();
  history_.push_back({stamp, odometry, correction_});
  // One reading older than the window stays, to interpolate at its edge.
  while (history_.size() > 2 && history_[1].stamp < stamp - options_.history) history_.pop_front();
}

int OdometryFusion::EntryAtOrBefore(double stamp) const {
  if (history_.empty() || stamp < history_.front().stamp - kStampEpsilon) return -1;
  int lo = 0, hi = static_cast<int>(history_.size()) - 1;
  while (lo < hi) {  // last index with history_[i].stamp <= stamp
    const int mid = (lo + hi + 1) / 2;
    if (history_[mid].stamp <= stamp + kStampEpsilon)
      lo = mid;
    else
      hi = mid - 1;
  }
  return lo;
}

std::optional<Pose2d> OdometryFusion::OdometryAt(double stamp) const {
  if (!std::isfinite(stamp) || history_.empty()) return std::nullopt;
  if (stamp > history_.back().stamp + kStampEpsilon) return std::nullopt;
  if (stamp < history_.back().stamp - options_.history) return std::nullopt;
  const int i = EntryAtOrBefore(stamp);
  if (i < 0) return std::nullopt;
  const Entry& a = history_[i];
  if (i + 1 >= static_cast<int>(history_.size()) || stamp - a.stamp < kStampEpsilon)
    return a.odometry;
  const Entry& b = history_[i + 1];
  return Interpolate(a.odometry, b.odometry, (stamp - a.stamp) / (b.stamp - a.stamp));
}

std::optional<Pose2d> OdometryFusion::EstimateAt(double stamp) const {
  const std::optional<Pose2d> odometry = OdometryAt(stamp);
  if (!odometry) return std::nullopt;
  return Compose(history_[EntryAtOrBefore(stamp)].correction, *odometry);
}

Pose2d OdometryFusion::Estimate() const {
  if (history_.empty()) return correction_;
  return Compose(correction_, history_.back().odometry);
}

FixOutcome OdometryFusion::ApplyFix(double stamp, const Pose2d& fix, double weight) {
  FixOutcome outcome;
  const std::optional<Pose2d> predicted = EstimateAt(stamp);
  if (!predicted || !fix.IsFinite()) {
    outcome.kind = FixOutcome::Kind::kRejectedStale;
    return outcome;
  }
  outcome.dx = fix.x - predicted->x;
  outcome.dy = fix.y - predicted->y;
  outcome.dtheta = AngleDifference(fix.theta, predicted->theta);
  if (std::hypot(outcome.dx, outcome.dy) > options_.max_position_jump ||
      std::abs(outcome.dtheta) > options_.max_heading_jump) {
    outcome.kind = FixOutcome::Kind::kRejectedJump;
    return outcome;
  }
  const double w = std::isfinite(weight) ? std::max(1.0, weight) : 1.0;
  const double position_gain = 1.0 - std::pow(1.0 - options_.position_gain, w);
  const double heading_gain = 1.0 - std::pow(1.0 - options_.heading_gain, w);
  const Pose2d corrected{predicted->x + position_gain * outcome.dx,
                         predicted->y + position_gain * outcome.dy,
                         NormalizeAngle(predicted->theta + heading_gain * outcome.dtheta)};
  // The rigid move of the estimate at the stamp, applied to the estimated
  // trajectory from the stamp on (so the odometry since carries it forward).
  const Pose2d move = Compose(corrected, predicted->Inverse());
  for (int i = std::max(0, EntryAtOrBefore(stamp)); i < static_cast<int>(history_.size()); ++i)
    history_[i].correction = Compose(move, history_[i].correction);
  correction_ = Compose(move, correction_);
  if (options_.drift_gain > 0.0) {
    const double since = stamp - last_fix_stamp_.value_or(first_stamp_.value_or(stamp));
    if (since > kStampEpsilon) drift_rate_ += options_.drift_gain * outcome.dtheta / since;
  }
  last_fix_stamp_ = stamp;
  return outcome;
}

}  // namespace palletdock
