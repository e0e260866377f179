// The fleet page's per-session record: bounded however long a docking runs,
// and what it draws computed right (known ellipse axes, block corners).
#include "server/session_trace.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "core/model/builtin_models.h"
#include "server/dock_session_slot.h"
#include "server/fleet_outcome.h"
#include "server/fleet_snapshot.h"
#include "server/metrics_sink.h"
#include "server/session_registry.h"

namespace palletdock::server {
namespace {

std::shared_ptr<const PalletModel> Euro() {
  return std::make_shared<const PalletModel>(*BuiltinModel("euro"));
}

DockingCommand Command(double x) {
  DockingCommand c;
  c.estimate.x = x;
  c.speed = 0.25;
  c.remaining = 10.0 - x;
  return c;
}

DockingStateChange State(DockingState state, const std::string& reason,
                         DockEndCause cause = DockEndCause::kNone) {
  return {state, cause, reason, 0.0};
}

// A straight path of `length` metres along x.
DockingPathAnnouncement StraightPath(double length) {
  auto path = std::make_shared<DockingPath>();
  path->id = 1;
  path->path = Path(Posture{}, {CurvatureSegment{0.0, 0.0, 0.0, 0.0, length}});
  return {path};
}

TEST(SessionTraceTest, ListsStayBoundedOverALongDocking) {
  SessionTrace trace("t1", "euro", false, Euro());
  for (int i = 0; i <= 20000; ++i) trace.Record({Command(0.01 * i)});
  for (int i = 0; i < 40; ++i)
    trace.Record({State(i % 2 ? DockingState::kFollowing : DockingState::kFinalApproach, "")});
  // 5 m sampled every 5 cm would be 101 points; 50 m would be 1001.
  trace.Record({StraightPath(50.0)});
  LocalizeRequest request;
  LaserScan scan;
  scan.angle_min = -0.5;
  scan.angle_increment = 1.0 / 9999;
  scan.range_max = 30.0;
  scan.ranges.assign(10000, 3.0);  // all within reach of the prior below
  request.scans = {scan};
  request.prior = Pose2d{3.0, 0.0, 0.0};
  trace.Localized(true, request, Status::Internal("no fit"));

  const TruckView view = trace.View();
  EXPECT_LE(view.trajectory.size(), SessionTrace::kMaxTrajectoryPoints);
  EXPECT_GE(view.trajectory.size(), SessionTrace::kMaxTrajectoryPoints / 2);
  // The whole drive, start to end, at a lower density.
  EXPECT_NEAR(view.trajectory.front().x(), 0.0, 1e-9);
  EXPECT_GT(view.trajectory.back().x(), 199.0);
  EXPECT_NEAR(view.estimate->x, 200.0, 1e-9);
  EXPECT_NEAR(view.remaining, -190.0, 1e-9);
  EXPECT_EQ(view.events.size(), SessionTrace::kMaxEvents);
  EXPECT_EQ(view.state, "following");  // the last of the 40
  EXPECT_LE(view.path.size(), SessionTrace::kMaxPathPoints);
  EXPECT_GE(view.path.size(), SessionTrace::kMaxPathPoints / 2);
  EXPECT_NEAR(view.path.front().x(), 0.0, 1e-9);
  EXPECT_NEAR(view.path.back().x(), 50.0, 1e-6);
  ASSERT_TRUE(view.last_localization);
  EXPECT_LE(view.last_localization->points.size(), SessionTrace::kMaxScanPoints);
  EXPECT_GT(view.last_localization->points.size(), 100u);
  EXPECT_EQ(view.last_localization->reason, "no fit");
  EXPECT_FALSE(view.last_localization->accepted);
}

TEST(SessionTraceTest, DrawsTheFitAsLocalizePlotDoes) {
  SessionTrace trace("t1", "euro", false, Euro());
  LocalizeResult result;
  result.accepted = true;
  LocalizedPallet pallet;
  pallet.pose = {2.0, 0.5, 0.3};
  // sigma 1 cm along x, 2 cm along y: the 3-sigma ellipse is 6 cm by 3 cm, its
  // major axis along y.
  pallet.covariance = Eigen::Vector3d(1e-4, 4e-4, 1e-6).asDiagonal();
  pallet.match_ratio = 0.9;
  result.pallets = {pallet};
  LocalizeRequest request;
  request.scans = {LaserScan{}};
  trace.Localized(false, request, result);
  const LocalizationView l = *trace.View().last_localization;
  EXPECT_TRUE(l.accepted);
  EXPECT_DOUBLE_EQ(l.match_ratio, 0.9);
  EXPECT_NEAR(l.ellipse.major, 0.06, 1e-9);
  EXPECT_NEAR(l.ellipse.minor, 0.03, 1e-9);
  EXPECT_NEAR(std::abs(std::cos(l.ellipse.angle)), 0.0, 1e-9);
  const PalletModel euro = *BuiltinModel("euro");
  ASSERT_EQ(l.outline.size(), euro.blocks().size());
  const PalletBlock& b = euro.blocks()[0];
  const Eigen::Vector2d corner = pallet.pose.Transform({b.x - 0.5 * b.depth, b.y - 0.5 * b.width});
  EXPECT_NEAR((l.outline[0][0] - corner).norm(), 0.0, 1e-12);
}

// The verdict goes to the page as the Localize RPC reports it, with what
// blocks the corridor; a failed localization has none.
TEST(SessionTraceTest, CarriesTheVerdictAndTheObstruction) {
  SessionTrace trace("t1", "euro", false, Euro());
  LocalizeResult blocked;
  blocked.verdict = LocalizeVerdict::kBlocked;
  RejectedCandidate candidate;
  candidate.pose = {2.0, 0.5, 0.3};
  candidate.entry_face = EntryFace::kLong;
  candidate.code = RejectionCode::kApproachBlocked;
  candidate.obstruction = ApproachObstruction{0.8, 0.2, -0.45};
  blocked.best_rejected = candidate;
  LocalizeRequest request;
  request.scans = {LaserScan{}};
  trace.Localized(true, request, blocked);
  LocalizationView l = *trace.View().last_localization;
  EXPECT_EQ(l.verdict, "blocked");
  EXPECT_EQ(l.entry_face, "long");
  ASSERT_TRUE(l.obstruction);
  EXPECT_DOUBLE_EQ(l.obstruction->distance, 0.8);
  FleetSnapshot snapshot;
  snapshot.trucks = {trace.View()};
  const std::string json = FleetJson(snapshot);
  EXPECT_NE(json.find(R"("verdict":"blocked","entry_face":"long",)"
                      R"("obstruction":{"distance":0.800,"width":0.200,"lateral":-0.450})"),
            std::string::npos)
      << json;

  trace.Localized(false, request, Status::Internal("vision: no image"));
  l = *trace.View().last_localization;
  EXPECT_EQ(l.verdict, "");
  EXPECT_FALSE(l.obstruction);
  snapshot.trucks = {trace.View()};
  EXPECT_NE(FleetJson(snapshot).find(R"("obstruction":null)"), std::string::npos);
}

TEST(SessionTraceTest, RegistryListsLiveThenEndedTrucksEachOnce) {
  NullMetricsSink metrics;
  SessionRegistry registry(100, 1e6, 1e6, &metrics);
  std::vector<std::shared_ptr<DockSessionSlot>> slots;
  for (int i = 0; i < 30; ++i) {
    auto slot = std::make_shared<DockSessionSlot>();
    slot->truck_id = "truck-" + std::to_string(i);
    slot->trace = std::make_shared<SessionTrace>(slot->truck_id, "euro", false, Euro());
    ASSERT_EQ(registry.Register(slot, nullptr), SessionRegistry::Outcome::kRegistered);
    slots.push_back(slot);
  }
  // 25 end; the newest 16 of them stay listed, after the 5 live ones.
  for (int i = 0; i < 25; ++i) {
    registry.Detach(*slots[i], false);
  }
  const auto traces = registry.Traces();
  ASSERT_EQ(traces.size(), 5u + SessionRegistry::kEndedKept);
  for (int i = 0; i < 5; ++i) EXPECT_FALSE(traces[i]->View().ended);
  EXPECT_EQ(traces[5]->truck_id(), "truck-24");
  EXPECT_TRUE(traces[5]->View().ended);
  EXPECT_EQ(traces.back()->truck_id(), "truck-9");
}

TEST(SessionTraceTest, JsonHasNoNanAndEscapesStrings) {
  FleetSnapshot snapshot;
  TruckView truck;
  truck.truck_id = "a\"b\\c\n";
  truck.lateral_error = std::nan("");
  snapshot.trucks = {truck};
  const std::string json = FleetJson(snapshot);
  EXPECT_NE(json.find(R"("truck_id":"a\"b\\c\u000a")"), std::string::npos) << json;
  EXPECT_NE(json.find(R"("lateral_error":null)"), std::string::npos) << json;
  EXPECT_EQ(json.find("nan"), std::string::npos) << json;
}

}  // namespace
}  // namespace palletdock::server

namespace palletdock::server {
namespace {

// The outcome codes of the fleet page, from the end cause a session reports
// (DockingStateChange::cause), never from the reason's words: the same reason
// with another cause gives the cause's code.
TEST(FleetOutcomeTest, EachEndHasItsCode) {
  const std::vector<std::pair<DockEndCause, std::string>> aborts = {
      {DockEndCause::kPalletNotFound, "pallet_not_found"},
      {DockEndCause::kNoPath, "no_path"},
      {DockEndCause::kReplanFailed, "no_path"},
      {DockEndCause::kTimeout, "controller_failed"},
      {DockEndCause::kTrackingError, "controller_failed"},
      {DockEndCause::kInvalidEstimate, "controller_failed"},
      {DockEndCause::kIdleTimeout, "idle_timeout"},
      {DockEndCause::kRateLimited, "rate_limited"},
      {DockEndCause::kBadInput, "bad_input"},
      {DockEndCause::kStreamEnded, "stream_closed"},
      {DockEndCause::kCancelledByTruck, "cancelled_by_truck"},
  };
  for (const auto& [cause, code] : aborts) {
    SessionTrace trace("t1", "euro", false, Euro());
    trace.Record({State(DockingState::kFollowing, ""), Command(1.0)});
    EXPECT_EQ(FleetOutcome(trace.View()), "docking");
    trace.Record({State(DockingState::kAborted, "pallet not found: words only", cause)});
    const TruckView view = trace.View();
    EXPECT_EQ(FleetOutcome(view), code) << code;
    EXPECT_TRUE(IsEndOutcome(FleetOutcome(view)));
    // The last command drove at 0.25 m/s; aborted, the truck stands.
    EXPECT_EQ(view.speed, 0.0) << code;
  }
  // An abort without a cause (none the session reports today): the plain "aborted".
  SessionTrace old("t1", "euro", false, Euro());
  old.Record({State(DockingState::kAborted, "pallet not found after 3 localizations")});
  EXPECT_EQ(FleetOutcome(old.View()), "aborted");
}

TEST(FleetOutcomeTest, LiveParkedAndDroppedSessions) {
  SessionTrace trace("t1", "euro", false, Euro());
  EXPECT_EQ(FleetOutcome(trace.View()), "localizing");
  trace.Record({State(DockingState::kFinalApproach, ""), Command(2.0)});
  EXPECT_EQ(FleetOutcome(trace.View()), "docking");
  trace.Parked();
  EXPECT_EQ(FleetOutcome(trace.View()), "parked");
  EXPECT_FALSE(IsEndOutcome("parked"));
  trace.Ended(SessionDrop::kNotResumed);
  EXPECT_EQ(FleetOutcome(trace.View()), "not_resumed");
  EXPECT_EQ(trace.View().speed, 0.0);

  SessionTrace replaced("t2", "euro", false, Euro());
  replaced.Record({State(DockingState::kFollowing, ""), Command(1.0)});
  replaced.Ended(SessionDrop::kReplaced);
  EXPECT_EQ(FleetOutcome(replaced.View()), "replaced");

  SessionTrace docked("t3", "euro", false, Euro());
  docked.Record({State(DockingState::kDocked, "reached the goal", DockEndCause::kDocked)});
  docked.Ended(SessionDrop::kClosed);
  EXPECT_EQ(FleetOutcome(docked.View()), "docked");
}

}  // namespace
}  // namespace palletdock::server
