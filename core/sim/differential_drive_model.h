#ifndef PALLETDOCK_CORE_SIM_DIFFERENTIAL_DRIVE_MODEL_H_
#define PALLETDOCK_CORE_SIM_DIFFERENTIAL_DRIVE_MODEL_H_

#include <cstdint>
#include <string>

#include "core/common/random.h"
#include "core/common/status.h"
#include "core/sim/vehicle_model.h"

namespace palletdock {

// The paper's differential-drive mockup (1.1 m diameter, in its PC-Sliding tests): two driven
// wheels on a common axle, the control point midway between them.
struct DifferentialDriveOptions {
  double track_width = 0.95;            // m between the wheels' contact points
  double max_wheel_speed = 1.0;         // m/s
  double max_wheel_acceleration = 1.0;  // m/s^2
  double wheel_lag = 0.08;              // s, first-order motor response
  VehicleDisturbanceOptions disturbance;

  bool IsValid(std::string* error) const;
};

class DifferentialDriveModel : public VehicleModel {
 public:
  // Errors: InvalidArgument naming the option or a non-finite start.
  static StatusOr<DifferentialDriveModel> Create(const Posture& start,
                                                 const DifferentialDriveOptions& options,
                                                 std::uint64_t seed);

  void Step(const VehicleCommand& command, double dt) override;
  Posture truth() const override { return truth_; }
  Posture odometry() const override { return odometry_; }
  double speed() const override { return true_speed_; }
  const char* name() const override { return "diff"; }

 private:
  DifferentialDriveModel(const Posture& start, const DifferentialDriveOptions& options,
                         std::uint64_t seed);

  DifferentialDriveOptions options_;
  Rng rng_;
  double slip_left_ = 0.0, slip_right_ = 0.0;  // per-run slip ratios
  double left_ = 0.0, right_ = 0.0;            // wheel rolling speeds
  double true_speed_ = 0.0;
  Posture truth_;
  Posture odometry_;
};

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_SIM_DIFFERENTIAL_DRIVE_MODEL_H_
