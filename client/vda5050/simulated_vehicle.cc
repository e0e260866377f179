#include "client/vda5050/simulated_vehicle.h"

#include <cmath>
#include <thread>

#include "core/planning/path_solver.h"
#include "core/planning/pc_sliding_controller.h"
#include "core/sim/lidar_simulator.h"
#include "core/sim/tricycle_forklift_model.h"
#include "proto/convert/scan_adapter.h"

namespace palletdock::vda5050 {
namespace {

constexpr double kPhysicsStep = 0.005;  // s

Posture ToMapPosture(const Pose2d& pose) { return {pose.x, pose.y, pose.theta, 0.0}; }

}  // namespace

StatusOr<std::unique_ptr<SimulatedVehicle>> SimulatedVehicle::Create(
    const SimulatedVehicleOptions& options) {
  if (!options.start.IsFinite()) return Status::InvalidArgument("start: not finite");
  if (!(options.scan_rate > 0.0 && options.scan_rate <= options.odometry_rate))
    return Status::InvalidArgument("scan rate: must be in (0, odometry rate]");
  if (!(options.odometry_rate > 0.0 && options.odometry_rate <= 1000.0))
    return Status::InvalidArgument("odometry rate: must be in (0, 1000] Hz");
  if (!(options.time_scale >= 0.0 && std::isfinite(options.time_scale)))
    return Status::InvalidArgument("time scale: must be >= 0 (0: unpaced)");
  if (options.footprint_rays < 2 || options.footprint_rays > 64)
    return Status::InvalidArgument("footprint rays: must be in [2, 64]");
  if (Status s = options.scene.Validate(); !s.ok())
    return Status::InvalidArgument("scene: " + s.message());
  StatusOr<TricycleForkliftModel> model = TricycleForkliftModel::Create(
      ToMapPosture(options.start), TricycleForkliftOptions{}, options.seed);
  if (!model.ok()) return model.status();
  return std::unique_ptr<SimulatedVehicle>(new SimulatedVehicle(
      options, std::make_unique<TricycleForkliftModel>(std::move(model).value())));
}

SimulatedVehicle::SimulatedVehicle(const SimulatedVehicleOptions& options,
                                   std::unique_ptr<VehicleModel> model)
    : options_(options),
      scanner_(SickS3000()),
      scan_rng_(Rng::Derive(options.seed, 7)),
      model_(std::move(model)) {
  scanner_.footprint_rays = options.footprint_rays;
  dt_ = 1.0 / options.odometry_rate;
  substeps_ = std::max(1, static_cast<int>(std::lround(dt_ / kPhysicsStep)));
  scan_every_ =
      std::max(1, static_cast<int>(std::lround(options.odometry_rate / options.scan_rate)));
  wall_anchor_ = std::chrono::steady_clock::now();
}

double SimulatedVehicle::StoppingLag() const { return TricycleForkliftOptions{}.drive_lag; }

Vehicle::Odometry SimulatedVehicle::OdometryLocked() const {
  return {static_cast<double>(tick_) * dt_, model_->odometry()};
}

// Keeps truck time at time_scale times wall time; a truck that fell behind
// (the agent was busy) starts a new anchor instead of rushing to catch up.
void SimulatedVehicle::Pace() {
  if (options_.time_scale <= 0.0) return;
  const double t = static_cast<double>(tick_) * dt_;
  const auto due =
      wall_anchor_ + std::chrono::duration_cast<std::chrono::nanoseconds>(
                         std::chrono::duration<double>((t - time_anchor_) / options_.time_scale));
  const auto now = std::chrono::steady_clock::now();
  if (now > due + std::chrono::milliseconds(200)) {
    wall_anchor_ = now;
    time_anchor_ = t;
    return;
  }
  std::this_thread::sleep_until(due);
}

Vehicle::Odometry SimulatedVehicle::Cycle(double speed, double curvature) {
  Odometry odometry;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const VehicleCommand command{std::isfinite(speed) ? speed : 0.0,
                                 std::isfinite(curvature) ? curvature : 0.0};
    for (int k = 0; k < substeps_; ++k) model_->Step(command, dt_ / substeps_);
    ++tick_;
    if (tick_ % scan_every_ == 0) {
      StatusOr<LidarSimulator> lidar =
          LidarSimulator::Create(options_.scene, scanner_, model_->truth().pose());
      if (lidar.ok())
        pending_scan_ = ScanToProto(lidar->Scan(scan_rng_, static_cast<double>(tick_) * dt_));
    }
    odometry = OdometryLocked();
  }
  Pace();
  return odometry;
}

Vehicle::Odometry SimulatedVehicle::CurrentOdometry() {
  std::lock_guard<std::mutex> lock(mutex_);
  return OdometryLocked();
}

std::optional<v1::LaserScan> SimulatedVehicle::TakeScan() {
  std::lock_guard<std::mutex> lock(mutex_);
  std::optional<v1::LaserScan> scan = std::move(pending_scan_);
  pending_scan_.reset();
  return scan;
}

std::string SimulatedVehicle::DriveTo(const Pose2d& goal, double max_speed,
                                      const std::function<Drive()>& control) {
  if (!goal.IsFinite()) return "goal: not finite";
  const PathSolver solver;
  const double deadline = Time() + options_.max_drive_time;
  // Plans from where the truck stands (again after every pause), then
  // follows the plan with PC-Sliding on the true posture.
  while (Time() < deadline) {
    const Posture from = Truth();
    if (std::hypot(goal.x - from.x, goal.y - from.y) < 0.01 &&
        std::abs(std::remainder(goal.theta - from.theta, 2.0 * M_PI)) < 0.01)
      return "";
    StatusOr<Path> path =
        solver.Solve({from.x, from.y, from.theta, 0.0}, {goal.x, goal.y, goal.theta, 0.0});
    if (!path.ok()) return "no path: " + path.status().message();
    StatusOr<PcSlidingController> controller =
        PcSlidingController::Create(path.value(), PcSlidingOptions{});
    if (!controller.ok()) return "no path: " + controller.status().message();
    bool replan = false;
    while (!replan && Time() < deadline) {
      const Drive what = control();
      if (what == Drive::kStop) {
        for (int k = 0; k < 500 && std::abs(Speed()) > 1e-3; ++k) Cycle(0.0, 0.0);
        return "stopped";
      }
      if (what == Drive::kHold) {
        for (int k = 0; k < 500 && std::abs(Speed()) > 1e-3; ++k) Cycle(0.0, 0.0);
        while (control() == Drive::kHold) Cycle(0.0, 0.0);
        replan = true;
        continue;
      }
      const ControlCommand command = controller->Update(Truth(), Time());
      if (command.state == DockingState::kDocked) {
        for (int k = 0; k < 500 && std::abs(Speed()) > 1e-4; ++k) Cycle(0.0, 0.0);
        return "";
      }
      if (command.state == DockingState::kAborted) return "navigation aborted: " + command.reason;
      double speed = command.speed;
      if (max_speed > 0.0) speed = std::clamp(speed, -max_speed, max_speed);
      Cycle(speed, command.curvature);
    }
  }
  for (int k = 0; k < 500 && std::abs(Speed()) > 1e-3; ++k) Cycle(0.0, 0.0);
  return "navigation timed out";
}

std::string SimulatedVehicle::SetForkHeight(double height) {
  if (!(std::isfinite(height) && height >= 0.0 && height <= 2.0))
    return "fork height: must be in [0, 2] m";
  std::lock_guard<std::mutex> lock(mutex_);
  fork_height_ = height;
  return "";
}

Pose2d SimulatedVehicle::MapPose() const { return Truth().pose(); }

double SimulatedVehicle::Speed() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return model_->speed();
}

double SimulatedVehicle::ForkHeight() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return fork_height_;
}

Posture SimulatedVehicle::Truth() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return model_->truth();
}

double SimulatedVehicle::Time() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return static_cast<double>(tick_) * dt_;
}

}  // namespace palletdock::vda5050
