#ifndef PALLETDOCK_SERVER_SESSION_TRACE_H_
#define PALLETDOCK_SERVER_SESSION_TRACE_H_

#include <Eigen/Core>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/docking/docking_events.h"
#include "core/geometry/pose2d.h"
#include "core/localize/localize_verdict.h"
#include "core/localize/localizer.h"
#include "core/model/model_deviation.h"
#include "core/model/model_outline.h"
#include "core/model/pallet_model.h"
#include "core/scan/laser_scan.h"
#include "server/session_drop.h"

namespace palletdock::server {

// Something that happened to a docking, for the fleet page's event list.
struct FleetEvent {
  double time = 0.0;  // s since the Unix epoch
  std::string truck_id;
  std::string kind;    // "started", "state", "parked", "resumed", "ended"
  std::string state;   // the session state after it ("following", ...)
  std::string detail;  // the reason, when there is one
};

// The last localization of a docking as the fleet page draws it, in the
// LIDAR frame at its scan.
struct LocalizationView {
  double time = 0.0;  // s since the Unix epoch, when its answer came
  bool initial = false;
  bool accepted = false;
  // The localizer's verdict (LocalizeVerdictName: "pickable", "blocked",
  // "no_entry_in_view", "nothing_found"); "" when it gave no answer (reason
  // says why).
  std::string verdict;
  std::string entry_face;  // of `pose` ("short", "long"); "" without one
  // With "blocked": what stands in the approach corridor, in the entry frame.
  std::optional<ApproachObstruction> obstruction;
  std::string reason;        // why not accepted
  double match_ratio = 0.0;  // of the pallet drawn (the best rejected when not accepted)
  std::string vision;        // "off", "applied" or "fallback"
  std::string vision_fallback_reason;
  double seconds = 0.0;  // the localizer's time
  int points_in_region = 0;
  // The last scan's returns around the pallet and its search window (what
  // the drawing shows), at most kMaxScanPoints.
  std::vector<Eigen::Vector2d> points;
  std::optional<Pose2d> pose;         // the fitted (or best rejected) pallet
  std::vector<BlockOutline> outline;  // its model's blocks at `pose`
  CovarianceEllipse ellipse;          // 3-sigma position ellipse (zero when rejected)
  std::optional<Pose2d> prior;        // the search window's centre
  SearchWindow window;
};

// One docking as the fleet page shows it: a bounded copy (SessionTrace::View).
struct TruckView {
  std::string truck_id;
  std::string model;
  bool camera = false;  // the truck streams images (vision filter)
  std::string state;    // "localizing", "following", "final_approach", "docked", "aborted"
  std::string cause;    // why it ended (DockEndCauseName), "" before
  std::string reason;   // of the last state change
  bool parked = false;  // its stream broke; kept for a resume
  bool ended = false;   // over for good (kept for a while for the page)
  SessionDrop dropped = SessionDrop::kNone;  // why the server dropped it, when it did
  double started = 0.0;                      // s since the Unix epoch
  double updated = 0.0;
  // The estimate of the last command (odometry frame), with its speed and
  // following errors.
  std::optional<Pose2d> estimate;
  double speed = 0.0;                        // m/s; 0 once docked, aborted or ended
  double remaining = 0.0;                    // m of path left
  double lateral_error = 0.0;                // m
  std::vector<Eigen::Vector2d> path;         // planned, odometry frame, at most kMaxPathPoints
  std::vector<Eigen::Vector2d> trajectory;   // estimates driven, at most kMaxTrajectoryPoints
  std::optional<Pose2d> pallet;              // in the odometry frame
  std::vector<BlockOutline> pallet_outline;  // its blocks there
  int localizations = 0;
  int localizations_accepted = 0;
  std::optional<LocalizationView> last_localization;
  std::deque<FleetEvent> events;  // oldest first, at most kMaxEvents
};

// What one docking has done, kept for the fleet page beside the session.
// The session's stream thread records its events here (the core's
// DockingEvents, the localizations it gets back); the page's threads copy a
// TruckView. Both hold only this trace's own lock, for a bounded copy, so a
// page never waits on, or slows, the session (which stays single-threaded,
// see DockSessionSlot). Every list is capped, so a page costs the same
// however long a docking runs.
class SessionTrace {
 public:
  // The page's drawings are a few hundred pixels wide: more points would
  // only make /fleet.json longer.
  static constexpr size_t kMaxScanPoints = 360;
  static constexpr size_t kMaxPathPoints = 200;
  static constexpr size_t kMaxTrajectoryPoints = 200;
  static constexpr size_t kMaxEvents = 16;

  SessionTrace(std::string truck_id, std::string model, bool camera,
               std::shared_ptr<const PalletModel> pallet_model);

  // The session's events (state changes, paths, commands, localizations),
  // in order, as the core reports them: the trace reads the codes and
  // poses, never the protos they are written to.
  void Record(const std::vector<DockingEvent>& events);
  // A localization answer of the session (`initial`: the first fit, on the
  // averaged scans of the standing truck), before the session applies it.
  void Localized(bool initial, const LocalizeRequest& request,
                 const StatusOr<LocalizeResult>& result);
  void Parked();
  void Resumed();
  // Over for good: `why` the server dropped it (the resume grace ran out,
  // the truck started anew), kNone or kClosed when it ended by itself.
  void Ended(SessionDrop why);

  TruckView View() const;
  const std::string& truck_id() const { return truck_id_; }

 private:
  void AddEvent(const std::string& kind, const std::string& detail);  // mutex_ held
  // One event of Record (mutex_ held).
  void OnEvent(const DockingStateChange& change);
  void OnEvent(const DockingLocalization& localization);
  void OnEvent(const DockingPathAnnouncement& announcement);
  void OnEvent(const DockingCommand& command);
  // Fills the drawing of view->last_localization from the raw answer (the
  // page's thread, outside the lock).
  void Draw(const LaserScan& scan, const ModelDeviation& deviation, TruckView* view) const;

  const std::string truck_id_;
  const std::shared_ptr<const PalletModel> model_;
  mutable std::mutex mutex_;
  TruckView view_;
  DockingState state_ = DockingState::kLocalizing;  // view_.state's code
  // The last localization's scan and the fit's deviation: drawn only when a
  // page asks (View), so that the session's thread only copies them.
  LaserScan last_scan_;
  ModelDeviation last_deviation_;
  size_t trajectory_stride_ = 1;  // commands per kept trajectory point
  size_t commands_ = 0;
};

// Seconds since the Unix epoch.
double WallSeconds();

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_SESSION_TRACE_H_
