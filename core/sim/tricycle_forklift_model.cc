#include "core/sim/tricycle_forklift_model.h"

#include <algorithm>
#include <cmath>

#include "core/common/option_checks.h"

namespace palletdock {
namespace {

double Actuate(double current, double target, double lag, double max_rate, double dt) {
  const double lagged = current + (target - current) * (1.0 - std::exp(-dt / lag));
  return std::clamp(lagged, current - max_rate * dt, current + max_rate * dt);
}

}  // namespace

bool TricycleForkliftOptions::IsValid(std::string* error) const {
  if (!IsPositiveFinite(wheelbase))
    return OptionError(error, "forklift.wheelbase: must be positive");
  if (!(IsPositiveFinite(max_steering_angle) && max_steering_angle < 1.5707))
    return OptionError(error, "forklift.max_steering_angle: must be in (0, pi/2)");
  if (!IsPositiveFinite(max_steering_rate))
    return OptionError(error, "forklift.max_steering_rate: must be positive");
  if (!IsPositiveFinite(steering_lag))
    return OptionError(error, "forklift.steering_lag: must be positive");
  if (!IsPositiveFinite(max_speed))
    return OptionError(error, "forklift.max_speed: must be positive");
  if (!IsPositiveFinite(max_acceleration))
    return OptionError(error, "forklift.max_acceleration: must be positive");
  if (!IsPositiveFinite(drive_lag))
    return OptionError(error, "forklift.drive_lag: must be positive");
  return disturbance.IsValid(error);
}

StatusOr<TricycleForkliftModel> TricycleForkliftModel::Create(
    const Posture& start, const TricycleForkliftOptions& options, std::uint64_t seed) {
  std::string error;
  if (!options.IsValid(&error)) return Status::InvalidArgument(error);
  if (!start.IsFinite()) return Status::InvalidArgument("start: posture is not finite");
  return TricycleForkliftModel(start, options, seed);
}

TricycleForkliftModel::TricycleForkliftModel(const Posture& start,
                                             const TricycleForkliftOptions& options,
                                             std::uint64_t seed)
    : options_(options), rng_(seed), truth_(start), odometry_(start) {
  const double slip = options_.disturbance.slip;
  drive_slip_ = rng_.Uniform(0.0, 2.0 * slip);
  steer_slip_ = rng_.Uniform(0.0, 2.0 * slip);
  // The truck starts with its wheel set for the start curvature.
  steering_ = std::clamp(std::atan(start.kappa * options_.wheelbase), -options_.max_steering_angle,
                         options_.max_steering_angle);
}

void TricycleForkliftModel::Step(const VehicleCommand& command, double dt) {
  const double target_steering =
      std::clamp(std::atan(command.curvature * options_.wheelbase), -options_.max_steering_angle,
                 options_.max_steering_angle);
  steering_ =
      Actuate(steering_, target_steering, options_.steering_lag, options_.max_steering_rate, dt);
  // The drive wheel turns with the steering, so the control point's speed is
  // its speed times cos(steering).
  const double target_wheel =
      std::clamp(command.speed / std::cos(steering_), -options_.max_speed, options_.max_speed);
  wheel_speed_ =
      Actuate(wheel_speed_, target_wheel, options_.drive_lag, options_.max_acceleration, dt);

  const VehicleDisturbanceOptions& d = options_.disturbance;
  const double effective_steering = steering_ * (1.0 - steer_slip_);
  const double ground = wheel_speed_ * (1.0 - drive_slip_ - rng_.Normal(0.0, 0.5 * d.slip));
  true_speed_ = ground * std::cos(effective_steering);
  truth_ = DriveArc(truth_, true_speed_ * dt, std::tan(effective_steering) / options_.wheelbase);

  const double read_wheel = wheel_speed_ * (1.0 + rng_.Normal(0.0, d.odometry_noise));
  const double read_steering = steering_ + rng_.Normal(0.0, d.steering_encoder_noise);
  odometry_ = DriveArc(odometry_, read_wheel * std::cos(read_steering) * dt,
                       std::tan(read_steering) / options_.wheelbase);
}

}  // namespace palletdock
