#ifndef PALLETDOCK_SERVER_DOCKING_SESSION_H_
#define PALLETDOCK_SERVER_DOCKING_SESSION_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/geometry/pose2d.h"
#include "core/localize/localizer.h"
#include "core/model/pallet_model.h"
#include "core/planning/path_solver.h"
#include "core/planning/pc_sliding_controller.h"
#include "core/planning/posture.h"
#include "core/planning/velocity_profile.h"
#include "core/scan/laser_scan.h"
#include "core/vision/camera_calibration.h"
#include "core/vision/colour_model.h"
#include "palletdock/v1/palletdock_service.pb.h"
#include "server/docking_session_options.h"

namespace palletdock::server {

// What a Dock stream's start message says, validated.
struct DockStartParams {
  std::string truck_id;
  VehicleLimits limits;
  VelocityProfileOptions velocity;
  Pose2d sensor_mounting;  // LIDAR in the vehicle frame
  Pose2d pallet_prior;     // pallet in the LIDAR frame at the start
  SearchWindow search;
  std::shared_ptr<const PalletModel> model;
  std::string model_name;
  // The camera's, when the truck streams images.
  std::optional<CameraCalibration> calibration;
  // start.colour_model, else the server's configured model.
  std::shared_ptr<const ColourModel> colour_model;
};

// A localization the session wants run (on the work pool) and what it needs
// to use the answer.
struct SessionLocalization {
  LocalizeRequest request;
  bool initial = false;
  Posture odometry_at_scan;  // the truck's odometry when the (last) scan came
  double scan_stamp = 0.0;
};

// One truck's docking, fed the stream's messages in order by one thread:
// localize the pallet from the first scans of the standing truck, plan the
// docking path in the odometry frame, then PC-Sliding on odometry corrected
// by periodic re-localizations of the pallet (a constant-gain complementary
// filter, the fusion core/sim/docking_simulation uses), until docked, aborted
// or cancelled. Each call appends the responses to send to `out`.
class DockingSession {
 public:
  DockingSession(const DockingSessionOptions& options, DockStartParams params);

  // Every odometry update gets exactly one command (zero speed while
  // localizing and after the end), plus any state change it causes.
  void OnOdometry(const Posture& odometry, double stamp, std::uint64_t sequence,
                  std::vector<v1::DockResponse>* out);

  // A scan (already validated). Returns the localization to start now, if one
  // is due and none is running.
  std::optional<SessionLocalization> OnScan(LaserScan scan, double stamp);

  // The answer to a localization OnScan returned.
  void OnLocalized(const SessionLocalization& job, const StatusOr<LocalizeResult>& result,
                   std::vector<v1::DockResponse>* out);

  // A localization OnScan returned could not be queued (the pool was full);
  // the next due scan tries again.
  void OnLocalizationRefused();

  // The truck cancelled or went away.
  void Cancel(const std::string& reason, std::vector<v1::DockResponse>* out);

  // A new stream took the session over: what the truck needs to go on where
  // it was (the current state, and the current path with its id).
  void Resumed(std::vector<v1::DockResponse>* out) const;

  // The id of the current path, 0 while there is none. Commands carry it.
  std::uint64_t path_id() const { return path_id_; }

  // Docked or aborted: nothing more will be sent.
  bool finished() const {
    return state_ == v1::DOCK_STATE_DOCKED || state_ == v1::DOCK_STATE_ABORTED;
  }
  v1::DockState state() const { return state_; }
  const std::string& final_reason() const { return final_reason_; }
  const DockStartParams& params() const { return params_; }

 private:
  void SetState(v1::DockState state, const std::string& reason, double stamp,
                std::vector<v1::DockResponse>* out);
  // Plans from the current estimate to the pallet and starts the controller.
  void StartFollowing(double stamp, std::vector<v1::DockResponse>* out);
  Posture Estimate() const;

  const DockingSessionOptions options_;
  const DockStartParams params_;
  PathSolver solver_;

  v1::DockState state_ = v1::DOCK_STATE_LOCALIZING;
  std::string final_reason_;
  bool localization_running_ = false;
  int failed_initial_attempts_ = 0;
  std::vector<LaserScan> initial_scans_;
  double last_relocalization_stamp_ = 0.0;

  Posture odometry_;  // latest odometry
  double odometry_stamp_ = 0.0;
  // Correction of the odometry frame: estimate = world_from_odometry_ * odometry.
  Pose2d world_from_odometry_;
  std::optional<Pose2d> pallet_;  // in the (corrected) odometry frame
  std::optional<PcSlidingController> controller_;
  std::uint64_t path_id_ = 0;
  v1::Path path_proto_;  // the current path as sent
};

// Ids for planned paths: a random 64-bit start drawn once per process, then
// consecutive, so that paths of one server never share an id and a
// restarted server's paths almost surely do not reuse an old one.
std::uint64_t NextPathId();

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_DOCKING_SESSION_H_
