#include "core/sim/differential_drive_model.h"

#include <algorithm>
#include <cmath>

#include "core/common/option_checks.h"

namespace palletdock {
namespace {

// First-order lag towards `target`, then the acceleration limit.
double Actuate(double current, double target, double lag, double max_rate, double dt) {
  const double lagged = current + (target - current) * (1.0 - std::exp(-dt / lag));
  return std::clamp(lagged, current - max_rate * dt, current + max_rate * dt);
}

// Speed and curvature of the midpoint from two wheel ground speeds. At a
// standstill the curvature is the one last seen (none is defined).
void Midpoint(double left, double right, double track, double* speed, double* kappa) {
  *speed = 0.5 * (left + right);
  if (std::abs(*speed) > 1e-6) *kappa = (right - left) / (track * *speed);
}

}  // namespace

bool DifferentialDriveOptions::IsValid(std::string* error) const {
  if (!IsPositiveFinite(track_width))
    return OptionError(error, "diff.track_width: must be positive");
  if (!IsPositiveFinite(max_wheel_speed))
    return OptionError(error, "diff.max_wheel_speed: must be positive");
  if (!IsPositiveFinite(max_wheel_acceleration))
    return OptionError(error, "diff.max_wheel_acceleration: must be positive");
  if (!IsPositiveFinite(wheel_lag)) return OptionError(error, "diff.wheel_lag: must be positive");
  return disturbance.IsValid(error);
}

StatusOr<DifferentialDriveModel> DifferentialDriveModel::Create(
    const Posture& start, const DifferentialDriveOptions& options, std::uint64_t seed) {
  std::string error;
  if (!options.IsValid(&error)) return Status::InvalidArgument(error);
  if (!start.IsFinite()) return Status::InvalidArgument("start: posture is not finite");
  return DifferentialDriveModel(start, options, seed);
}

DifferentialDriveModel::DifferentialDriveModel(const Posture& start,
                                               const DifferentialDriveOptions& options,
                                               std::uint64_t seed)
    : options_(options), rng_(seed), truth_(start), odometry_(start) {
  const double slip = options_.disturbance.slip;
  slip_left_ = rng_.Uniform(0.0, 2.0 * slip);
  slip_right_ = rng_.Uniform(0.0, 2.0 * slip);
}

void DifferentialDriveModel::Step(const VehicleCommand& command, double dt) {
  const double half = 0.5 * options_.track_width;
  double target_left = command.speed * (1.0 - command.curvature * half);
  double target_right = command.speed * (1.0 + command.curvature * half);
  // Saturate both wheels by the same factor: the commanded curvature is kept
  // and only the speed drops.
  const double peak = std::max(std::abs(target_left), std::abs(target_right));
  if (peak > options_.max_wheel_speed) {
    target_left *= options_.max_wheel_speed / peak;
    target_right *= options_.max_wheel_speed / peak;
  }
  left_ = Actuate(left_, target_left, options_.wheel_lag, options_.max_wheel_acceleration, dt);
  right_ = Actuate(right_, target_right, options_.wheel_lag, options_.max_wheel_acceleration, dt);

  const VehicleDisturbanceOptions& d = options_.disturbance;
  const double ground_left = left_ * (1.0 - slip_left_ - rng_.Normal(0.0, 0.5 * d.slip));
  const double ground_right = right_ * (1.0 - slip_right_ - rng_.Normal(0.0, 0.5 * d.slip));
  double kappa = truth_.kappa;
  Midpoint(ground_left, ground_right, options_.track_width, &true_speed_, &kappa);
  truth_ = DriveArc(truth_, true_speed_ * dt, kappa);

  const double read_left = left_ * (1.0 + rng_.Normal(0.0, d.odometry_noise));
  const double read_right = right_ * (1.0 + rng_.Normal(0.0, d.odometry_noise));
  double measured_speed = 0.0, measured_kappa = odometry_.kappa;
  Midpoint(read_left, read_right, options_.track_width, &measured_speed, &measured_kappa);
  odometry_ = DriveArc(odometry_, measured_speed * dt, measured_kappa);
}

}  // namespace palletdock
