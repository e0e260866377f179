#ifndef PALLETDOCK_CLIENT_VDA5050_SIMULATED_VEHICLE_H_
#define PALLETDOCK_CLIENT_VDA5050_SIMULATED_VEHICLE_H_

#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "client/vda5050/vehicle.h"
#include "core/common/random.h"
#include "core/common/status.h"
#include "core/sim/scanner.h"
#include "core/sim/scene.h"
#include "core/sim/vehicle_model.h"

namespace palletdock::vda5050 {

struct SimulatedVehicleOptions {
  // Where the truck starts on the map; the odometry frame starts there too.
  Pose2d start;
  std::string map_id = "sim";
  // The world in the map frame: pallets, boxes, walls. The LIDAR (a SICK
  // S3000) sits at the control point looking along x.
  Scene scene;
  double scan_rate = 25.0;      // Hz
  double odometry_rate = 50.0;  // Hz: the docking's control cycle
  // Truck seconds per wall second (1: real time); 0 runs as fast as the
  // agent asks. Above a few times real time, mind the server's per-truck
  // rate_limits.stream_messages (75 messages per truck second).
  double time_scale = 1.0;
  // Rays traced across each beam's footprint (the simulator's 2 to 64).
  int footprint_rays = 4;
  // Navigation between nodes gives up after this long (truck time).
  double max_drive_time = 120.0;  // s
  std::uint64_t seed = 1;
};

// The simulator's tricycle forklift as a VDA 5050 vehicle: edges are driven
// as polynomial-curvature paths to the node with the PC-Sliding controller
// on the truck's true pose (a truck's own navigation, perfectly localised),
// the docking's commands drive the same vehicle model, the LIDAR simulator
// scans the scene from its true pose, and the forks move instantly.
class SimulatedVehicle : public Vehicle {
 public:
  static StatusOr<std::unique_ptr<SimulatedVehicle>> Create(const SimulatedVehicleOptions& options);

  std::string DriveTo(const Pose2d& goal, double max_speed,
                      const std::function<Drive()>& control) override;
  Odometry Cycle(double speed, double curvature) override;
  Odometry CurrentOdometry() override;
  std::optional<v1::LaserScan> TakeScan() override;
  Pose2d SensorMounting() const override { return {}; }
  double StoppingLag() const override;
  std::string SetForkHeight(double height) override;
  Pose2d MapPose() const override;
  std::string MapId() const override { return options_.map_id; }
  double Speed() const override;
  double ForkHeight() const override;
  // The simulated truck's battery never drains.
  double BatteryCharge() const override { return 100.0; }
  bool Charging() const override { return false; }

  // For tests: the true posture (map frame), and the seconds of truck time.
  Posture Truth() const;
  double Time() const;

 private:
  SimulatedVehicle(const SimulatedVehicleOptions& options, std::unique_ptr<VehicleModel> model);
  Odometry OdometryLocked() const;
  void Pace();

  const SimulatedVehicleOptions options_;
  ScannerSpec scanner_;
  Rng scan_rng_;
  double dt_ = 0.02;
  int substeps_ = 4;
  int scan_every_ = 2;
  mutable std::mutex mutex_;  // guards the rest
  std::unique_ptr<VehicleModel> model_;
  std::uint64_t tick_ = 0;
  double fork_height_ = 0.0;
  std::optional<v1::LaserScan> pending_scan_;
  std::chrono::steady_clock::time_point wall_anchor_;
  double time_anchor_ = 0.0;
};

}  // namespace palletdock::vda5050

#endif  // PALLETDOCK_CLIENT_VDA5050_SIMULATED_VEHICLE_H_
