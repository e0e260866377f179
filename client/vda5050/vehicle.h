#ifndef PALLETDOCK_CLIENT_VDA5050_VEHICLE_H_
#define PALLETDOCK_CLIENT_VDA5050_VEHICLE_H_

#include <functional>
#include <optional>
#include <string>

#include "core/geometry/pose2d.h"
#include "core/planning/posture.h"
#include "palletdock/v1/scan.pb.h"

namespace palletdock::vda5050 {

// What the agent asks of the truck it runs on: the truck's own navigation,
// drive, forks and sensors. An integrator implements it for a real truck
// (docs/vda5050.md "The vehicle interface"); SimulatedVehicle implements it
// for the simulator. The agent calls it from one thread at a time, except
// the const accessors, which the state publisher calls from another thread
// (they must be thread-safe).
class Vehicle {
 public:
  virtual ~Vehicle() = default;

  // What a navigation step may do next, asked every control cycle.
  enum class Drive { kGo, kHold, kStop };

  // Drives along an order's edge to `goal` (map frame, metres and radians)
  // with the truck's own navigation, at most `max_speed` m/s (0: the truck's
  // own limit). Calls `control` every cycle: kHold stands still (a pause)
  // until it says kGo again, kStop brakes to a stand and returns. Returns ""
  // when the truck stands at `goal` within its own tolerance, else why not
  // ("stopped", "no path: ...").
  virtual std::string DriveTo(const Pose2d& goal, double max_speed,
                              const std::function<Drive()>& control) = 0;

  // The docking's control cycle, on the truck's odometry clock: applies
  // (speed m/s, curvature 1/m) until the next odometry update (a real
  // truck sets its drive and waits for its next odometry tick) and returns
  // the posture then, in the odometry frame, with its stamp in seconds.
  struct Odometry {
    double stamp = 0.0;
    Posture posture;
  };
  virtual Odometry Cycle(double speed, double curvature) = 0;
  // The odometry now, without moving.
  virtual Odometry CurrentOdometry() = 0;

  // The newest LIDAR scan since the last call, or none (stamp on the
  // odometry clock, in the LIDAR frame).
  virtual std::optional<v1::LaserScan> TakeScan() = 0;
  // The LIDAR's pose in the vehicle frame (the control point's).
  virtual Pose2d SensorMounting() const = 0;
  // The drive's lag, seconds (DockStart's vehicle.stopping_lag).
  virtual double StoppingLag() const = 0;

  // Moves the forks to `height` metres above the floor (a lift once the
  // truck is docked); "" when done, else why not.
  virtual std::string SetForkHeight(double height) = 0;

  // Thread-safe: the truck's pose in the map frame (VDA agvPosition), its
  // map, its speed (m/s, signed) and the fork height.
  virtual Pose2d MapPose() const = 0;
  virtual std::string MapId() const = 0;
  virtual double Speed() const = 0;
  virtual double ForkHeight() const = 0;
  // Thread-safe: the battery's charge in percent (0 to 100) and whether it charges.
  virtual double BatteryCharge() const = 0;
  virtual bool Charging() const = 0;
};

}  // namespace palletdock::vda5050

#endif  // PALLETDOCK_CLIENT_VDA5050_VEHICLE_H_
