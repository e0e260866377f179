#ifndef PALLETDOCK_CORE_DOCKING_DOCKING_SESSION_H_
#define PALLETDOCK_CORE_DOCKING_DOCKING_SESSION_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/docking/docking_events.h"
#include "core/docking/docking_session_options.h"
#include "core/docking/odometry_fusion.h"
#include "core/geometry/pose2d.h"
#include "core/localize/localizer.h"
#include "core/planning/path_solver.h"
#include "core/planning/pc_sliding_controller.h"
#include "core/planning/posture.h"
#include "core/planning/velocity_profile.h"
#include "core/scan/laser_scan.h"

namespace palletdock {

// What a docking starts from (a Dock stream's start message, validated).
struct DockingSessionParams {
  VehicleLimits limits;
  VelocityProfileOptions velocity;
  Pose2d sensor_mounting;  // LIDAR in the vehicle frame
  Pose2d pallet_prior;     // pallet in the LIDAR frame at the start
  SearchWindow search;
  // The drive's lag (start.vehicle.stopping_lag); the options' when unset.
  std::optional<double> stopping_lag;
};

// A localization the session wants run (on the work pool) and what it needs
// to use the answer.
struct SessionLocalization {
  LocalizeRequest request;
  bool initial = false;
  Posture odometry_at_scan;  // the truck's odometry when the (last) scan came
  double odometry_stamp_at_scan = 0.0;
  // The (last) scan's stamp on the odometry clock; its fix is applied at the
  // odometry of this stamp. Without a stamp, the odometry when it came.
  double scan_stamp = 0.0;
  bool scan_stamped = false;
};

// One truck's docking, fed the stream's messages in order by one thread:
// localize the pallet from the first scans of the standing truck, plan the
// docking path in the odometry frame, then PC-Sliding on odometry corrected
// by periodic re-localizations of the pallet (core/docking's OdometryFusion,
// the filter core/sim/docking_simulation uses: each fix is compared with the
// estimate at its scan's stamp and carried forward by the odometry since),
// until docked, aborted or cancelled. Each call appends what the truck is to
// be told to `out`, in order (the server writes each event as one
// DockResponse); the session knows no protobuf.
class DockingSession {
 public:
  DockingSession(const DockingSessionOptions& options, DockingSessionParams params);

  // Every odometry update gets exactly one command (zero speed while
  // localizing and after the end), plus any state change it causes.
  // `command_delay` is the truck's odometry.command_delay, if it sent one:
  // the controller then steers the estimate predicted that far ahead.
  void OnOdometry(const Posture& odometry, double stamp, std::uint64_t sequence,
                  std::optional<double> command_delay, std::vector<DockingEvent>* out);

  // A scan (already validated), with its stamp on the odometry clock if it
  // has one. Returns the localization to start now, if one is due and none
  // is running.
  std::optional<SessionLocalization> OnScan(LaserScan scan, std::optional<double> stamp);

  // The answer to a localization OnScan returned.
  void OnLocalized(const SessionLocalization& job, const StatusOr<LocalizeResult>& result,
                   std::vector<DockingEvent>* out);

  // A localization OnScan returned could not be queued (the pool was full);
  // the next due scan tries again.
  void OnLocalizationRefused();

  // Ends the docking from outside (`cause` one of IsCancellation's: the
  // truck cancelled or went away, bad input, the idle timeout); `reason`
  // says it to people.
  void Cancel(DockEndCause cause, const std::string& reason, std::vector<DockingEvent>* out);

  // A new stream took the session over: what the truck needs to go on where
  // it was (the current state, and the current path with its id).
  void Resumed(std::vector<DockingEvent>* out) const;

  // The id of the current path, 0 while there is none. Commands carry it.
  std::uint64_t path_id() const { return path_ ? path_->id : 0; }

  // Docked or aborted: nothing more will be sent.
  bool finished() const { return IsFinal(state_); }
  DockingState state() const { return state_; }
  // Why it ended (kNone before), and that said for people.
  DockEndCause end_cause() const { return end_cause_; }
  const std::string& final_reason() const { return final_reason_; }
  const DockingSessionParams& params() const { return params_; }

 private:
  void SetState(DockingState state, DockEndCause cause, const std::string& reason, double stamp,
                std::vector<DockingEvent>* out);
  // Plans from the current estimate to the pallet and starts the controller.
  void StartFollowing(double stamp, std::vector<DockingEvent>* out);
  Posture Estimate() const;
  // The speed cap of near_max_fix_age (infinity when it does not act).
  double NearSpeedLimit() const;
  // How many scheduled fixes a fix at `fix_stamp` stands for (OdometryFusion::ApplyFix).
  double FixWeight(double fix_stamp) const;
  // Applies a localization answer; false when it must wait for the
  // odometry of its scan's stamp (the scan came before that update).
  bool ApplyLocalized(const SessionLocalization& job, const StatusOr<LocalizeResult>& result,
                      std::vector<DockingEvent>* out);
  // The odometry of the job's scan: at its stamp, or when it came.
  std::optional<Pose2d> OdometryAtScan(const SessionLocalization& job, bool* wait) const;

  const DockingSessionOptions options_;
  const DockingSessionParams params_;
  PathSolver solver_;

  DockingState state_ = DockingState::kLocalizing;
  DockEndCause end_cause_ = DockEndCause::kNone;
  std::string final_reason_;
  bool localization_running_ = false;
  int failed_initial_attempts_ = 0;
  std::vector<LaserScan> initial_scans_;
  double last_relocalization_stamp_ = 0.0;

  Posture odometry_;  // latest odometry
  double odometry_stamp_ = 0.0;
  bool has_odometry_ = false;
  // Odometry corrected by the re-localizations, with the odometry history
  // that fixes of late scans are applied at.
  OdometryFusion fusion_;
  // A localization answer waiting for the odometry of its scan's stamp.
  std::optional<std::pair<SessionLocalization, StatusOr<LocalizeResult>>> waiting_;
  std::optional<Pose2d> pallet_;  // in the (corrected) odometry frame
  // The face the first fix reported; re-localizations look for it alone.
  EntryFace pallet_face_ = EntryFace::kShort;
  std::optional<PcSlidingController> controller_;
  // Smoothed odometry.command_delay (0 until the truck sends one) and the
  // last commanded speed, which the truck drives during that delay.
  double command_delay_ = 0.0;
  double last_speed_ = 0.0;
  double remaining_ = 1e9;  // path left at the last command
  // The odometry at the scan of the last applied fix (the first fit's
  // included), for near_max_fix_age.
  std::optional<Pose2d> last_fix_odometry_;
  std::optional<double> last_fix_stamp_;
  std::shared_ptr<const DockingPath> path_;  // the current path, as announced
};

// Ids for planned paths: a random 64-bit start drawn once per process, then
// consecutive, so that paths of one server never share an id and a
// restarted server's paths almost surely do not reuse an old one.
std::uint64_t NextPathId();

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_DOCKING_DOCKING_SESSION_H_
