// The docking session on core types: its states, the first fit that plans
// the path, the re-localization schedule and fixes, and its ends, against
// answers known from the geometry given (a localizer answer is made up for
// a pallet at a known pose, so the session's frame arithmetic is checked, not
// the localizer's).
#include "core/docking/docking_session.h"

#include <gtest/gtest.h>

#include <cmath>
#include <variant>
#include <vector>

#include "core/planning/docking_goal.h"

namespace palletdock {
namespace {

constexpr double kTolerance = 1e-9;

template <typename Event>
std::vector<Event> All(const std::vector<DockingEvent>& events) {
  std::vector<Event> found;
  for (const DockingEvent& event : events)
    if (const Event* e = std::get_if<Event>(&event)) found.push_back(*e);
  return found;
}

LaserScan AnyScan() {
  LaserScan scan;
  scan.angle_min = -0.5;
  scan.angle_increment = 0.01;
  scan.range_min = 0.05;
  scan.range_max = 30.0;
  scan.ranges.assign(101, 2.0);
  return scan;
}

// A localizer answer: the pallet found at `pose` in the LIDAR frame.
LocalizeResult Found(const Pose2d& pose) {
  LocalizeResult result;
  result.accepted = true;
  LocalizedPallet pallet;
  pallet.pose = pose;
  pallet.match_ratio = 0.9;
  result.pallets.push_back(pallet);
  return result;
}

LocalizeResult NotFound(const std::string& reason) {
  LocalizeResult result;
  result.accepted = false;
  result.reason = reason;
  return result;
}

class DockingSessionTest : public ::testing::Test {
 protected:
  DockingSessionTest() : session_(options_, Params()) {}

  static DockingSessionParams Params() {
    DockingSessionParams params;
    params.sensor_mounting = {0.5, 0.0, 0.0};
    params.pallet_prior = {3.0, 0.2, 0.05};
    return params;
  }

  // Odometry at `stamp` and the session's answer to it.
  std::vector<DockingEvent> Odometry(const Posture& posture, double stamp) {
    std::vector<DockingEvent> events;
    session_.OnOdometry(posture, stamp, ++sequence_, std::nullopt, &events);
    return events;
  }

  // The scans of the standing truck, up to the first localization.
  SessionLocalization FirstJob() {
    Odometry({}, 0.0);
    for (int i = 1; i < options_.initial_scans; ++i)
      EXPECT_FALSE(session_.OnScan(AnyScan(), 0.0)) << "scan " << i;
    std::optional<SessionLocalization> job = session_.OnScan(AnyScan(), 0.0);
    EXPECT_TRUE(job);
    return job.value_or(SessionLocalization{});
  }

  DockingSessionOptions options_;
  DockingSession session_;
  std::uint64_t sequence_ = 0;
};

TEST_F(DockingSessionTest, LocalizingTheStandingTruckCommandsStandstill) {
  const std::vector<DockingCommand> commands = All<DockingCommand>(Odometry({}, 0.0));
  ASSERT_EQ(commands.size(), 1u);
  EXPECT_EQ(commands[0].sequence, 1u);
  EXPECT_EQ(commands[0].state, DockingState::kLocalizing);
  EXPECT_EQ(commands[0].speed, 0.0);
  EXPECT_EQ(commands[0].path_id, 0u);
  EXPECT_EQ(session_.state(), DockingState::kLocalizing);
}

TEST_F(DockingSessionTest, TheFirstLocalizationAveragesTheInitialScansAroundThePrior) {
  const SessionLocalization job = FirstJob();
  EXPECT_TRUE(job.initial);
  EXPECT_EQ(job.request.scans.size(), static_cast<size_t>(options_.initial_scans));
  ASSERT_TRUE(job.request.prior);
  EXPECT_NEAR(job.request.prior->x, 3.0, kTolerance);
  EXPECT_NEAR(job.request.prior->theta, 0.05, kTolerance);
  // One localization at a time: scans meanwhile start none.
  EXPECT_FALSE(session_.OnScan(AnyScan(), 0.0));
}

TEST_F(DockingSessionTest, TheFirstFitPlansAPathToTheDockingGoalAndFollowsIt) {
  const SessionLocalization job = FirstJob();
  const Pose2d in_lidar{2.8, 0.1, 0.02};
  std::vector<DockingEvent> events;
  session_.OnLocalized(job, Found(in_lidar), &events);

  // The truck stood at the odometry origin: the pallet is the LIDAR's fit
  // carried through the sensor mounting.
  const Pose2d pallet = Compose(Params().sensor_mounting, in_lidar);
  const std::vector<DockingLocalization> fixes = All<DockingLocalization>(events);
  ASSERT_EQ(fixes.size(), 1u);
  EXPECT_TRUE(fixes[0].initial);
  EXPECT_TRUE(fixes[0].applied);
  ASSERT_TRUE(fixes[0].pallet_in_odometry);
  EXPECT_NEAR(fixes[0].pallet_in_odometry->x, pallet.x, kTolerance);
  EXPECT_NEAR(fixes[0].pallet_in_odometry->y, pallet.y, kTolerance);
  EXPECT_NEAR(fixes[0].pallet_in_odometry->theta, pallet.theta, kTolerance);

  const std::vector<DockingPathAnnouncement> paths = All<DockingPathAnnouncement>(events);
  ASSERT_EQ(paths.size(), 1u);
  const DockingPath& path = *paths[0].path;
  EXPECT_NE(path.id, 0u);
  const StatusOr<DockingGoal> goal = ComputeDockingGoal(pallet, options_.goal);
  ASSERT_TRUE(goal.ok());
  EXPECT_NEAR(path.goal.x, goal->entry.x, kTolerance);
  EXPECT_NEAR(path.goal.y, goal->entry.y, kTolerance);
  const Posture end = path.path.End();
  EXPECT_NEAR(end.x, goal->entry.x, 1e-3);
  EXPECT_NEAR(end.y, goal->entry.y, 1e-3);

  const std::vector<DockingStateChange> changes = All<DockingStateChange>(events);
  ASSERT_EQ(changes.size(), 1u);
  EXPECT_EQ(changes[0].state, DockingState::kFollowing);
  EXPECT_EQ(session_.path_id(), path.id);

  // Commands now steer along that path.
  const std::vector<DockingCommand> commands = All<DockingCommand>(Odometry({}, 0.02));
  ASSERT_EQ(commands.size(), 1u);
  EXPECT_EQ(commands[0].path_id, path.id);
  EXPECT_EQ(commands[0].state, DockingState::kFollowing);
  EXPECT_GT(commands[0].remaining, 1.0);
}

TEST_F(DockingSessionTest, FailedFirstFitsAbortAfterTheAttemptsNamingTheReason) {
  for (int attempt = 1; attempt <= options_.max_localize_attempts; ++attempt) {
    SessionLocalization job;
    for (int i = 0; i < options_.initial_scans; ++i) {
      if (std::optional<SessionLocalization> due = session_.OnScan(AnyScan(), 0.0)) job = *due;
    }
    EXPECT_TRUE(job.initial) << "attempt " << attempt;
    std::vector<DockingEvent> events;
    session_.OnLocalized(job, NotFound("no pallet in the window"), &events);
    EXPECT_EQ(All<DockingLocalization>(events).size(), 1u);
    EXPECT_EQ(session_.finished(), attempt == options_.max_localize_attempts);
  }
  EXPECT_EQ(session_.state(), DockingState::kAborted);
  EXPECT_EQ(session_.end_cause(), DockEndCause::kPalletNotFound);
  EXPECT_EQ(session_.final_reason(),
            "pallet not found after 3 localizations: no pallet in the window");
}

TEST_F(DockingSessionTest, AReLocalizationPullsTheEstimateTowardsTheFix) {
  const SessionLocalization first = FirstJob();
  const Pose2d in_lidar{2.8, 0.0, 0.0};
  std::vector<DockingEvent> events;
  session_.OnLocalized(first, Found(in_lidar), &events);
  const Pose2d pallet = Compose(Params().sensor_mounting, in_lidar);

  // The odometry says the truck drove 1 m straight; it truly drifted 5 cm
  // to the left. The re-localization sees the pallet from the true pose.
  const Posture odometry{1.0, 0.0, 0.0, 0.0};
  const Pose2d truth{1.0, 0.05, 0.0};
  const double stamp = 1.0;  // past the re-localization period
  Odometry(odometry, stamp);
  std::optional<SessionLocalization> job = session_.OnScan(AnyScan(), stamp);
  ASSERT_TRUE(job);
  EXPECT_FALSE(job->initial);
  const Pose2d seen = Compose(Compose(truth, Params().sensor_mounting).Inverse(), pallet);
  events.clear();
  session_.OnLocalized(*job, Found(seen), &events);
  const std::vector<DockingLocalization> fixes = All<DockingLocalization>(events);
  ASSERT_EQ(fixes.size(), 1u);
  EXPECT_TRUE(fixes[0].applied);

  // A constant-gain blend: the estimate moves fix_gain of the way for each
  // fix the schedule expected since the first fit (two periods of 0.5 s:
  // this one and one that never came), as two equal fixes would have.
  const std::vector<DockingCommand> commands =
      All<DockingCommand>(Odometry(odometry, stamp + 0.02));
  ASSERT_EQ(commands.size(), 1u);
  ASSERT_EQ(options_.relocalize_period, 0.5);
  const double two_fixes = options_.fusion.position_gain + (1.0 - options_.fusion.position_gain) * options_.fusion.position_gain;
  EXPECT_NEAR(commands[0].estimate.y, two_fixes * truth.y, 1e-6);
  EXPECT_NEAR(commands[0].estimate.x, 1.0, 1e-6);

  // The next one, one period later, moves it fix_gain of what is left.
  const double next = stamp + options_.relocalize_period;
  Odometry(odometry, next);
  job = session_.OnScan(AnyScan(), next);
  ASSERT_TRUE(job);
  events.clear();
  session_.OnLocalized(*job, Found(seen), &events);
  ASSERT_TRUE(All<DockingLocalization>(events).at(0).applied);
  const std::vector<DockingCommand> after = All<DockingCommand>(Odometry(odometry, next + 0.02));
  ASSERT_EQ(after.size(), 1u);
  const double left = (1.0 - two_fixes) * truth.y;
  EXPECT_NEAR(after[0].estimate.y, truth.y - (1.0 - options_.fusion.position_gain) * left, 1e-6);
}

TEST_F(DockingSessionTest, ACancelledSessionAbortsAndAResumeRepeatsItsStateAndPath) {
  const SessionLocalization job = FirstJob();
  std::vector<DockingEvent> events;
  session_.OnLocalized(job, Found({2.8, 0.0, 0.0}), &events);
  const std::uint64_t path_id = session_.path_id();

  events.clear();
  session_.Resumed(&events);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(std::get<DockingStateChange>(events[0]).state, DockingState::kFollowing);
  EXPECT_EQ(std::get<DockingStateChange>(events[0]).reason, "resumed");
  EXPECT_EQ(std::get<DockingStateChange>(events[0]).cause, DockEndCause::kNone);
  EXPECT_EQ(std::get<DockingPathAnnouncement>(events[1]).path->id, path_id);

  events.clear();
  session_.Cancel(DockEndCause::kCancelledByTruck, "by the truck", &events);
  EXPECT_TRUE(session_.finished());
  EXPECT_EQ(session_.end_cause(), DockEndCause::kCancelledByTruck);
  ASSERT_EQ(All<DockingStateChange>(events).size(), 1u);
  EXPECT_EQ(All<DockingStateChange>(events)[0].cause, DockEndCause::kCancelledByTruck);
  // A resume of the ended session repeats its end with its cause.
  events.clear();
  session_.Resumed(&events);
  EXPECT_EQ(std::get<DockingStateChange>(events[0]).state, DockingState::kAborted);
  EXPECT_EQ(std::get<DockingStateChange>(events[0]).cause, DockEndCause::kCancelledByTruck);
  EXPECT_EQ(session_.final_reason(), "cancelled: by the truck");
  const std::vector<DockingCommand> after = All<DockingCommand>(Odometry({}, 0.5));
  ASSERT_EQ(after.size(), 1u);
  EXPECT_EQ(after[0].speed, 0.0);
  EXPECT_EQ(after[0].state, DockingState::kAborted);
}

}  // namespace
}  // namespace palletdock
