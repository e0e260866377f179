#include "proto/convert/docking_adapter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

namespace palletdock {
namespace {

// Every state and end cause has its own code, and each code comes back as
// the value it was made from (the codes clients switch on).
TEST(DockingAdapterTest, StatesAndCausesMapOneToOne) {
  const DockingState states[] = {DockingState::kLocalizing, DockingState::kFollowing,
                                 DockingState::kFinalApproach, DockingState::kDocked,
                                 DockingState::kAborted};
  const v1::DockState codes[] = {v1::DOCK_STATE_LOCALIZING, v1::DOCK_STATE_FOLLOWING,
                                 v1::DOCK_STATE_FINAL_APPROACH, v1::DOCK_STATE_DOCKED,
                                 v1::DOCK_STATE_ABORTED};
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(DockStateToProto(states[i]), codes[i]) << DockingStateName(states[i]);
    EXPECT_EQ(DockStateFromProto(codes[i]), states[i]);
  }
  EXPECT_FALSE(DockStateFromProto(v1::DOCK_STATE_UNSPECIFIED).has_value());
  EXPECT_FALSE(DockStateFromProto(static_cast<v1::DockState>(99)).has_value());

  // The proto enum's every value but UNSPECIFIED is one cause, and back.
  const google::protobuf::EnumDescriptor* causes = v1::DockEndCause_descriptor();
  for (int i = 0; i < causes->value_count(); ++i) {
    const auto code = static_cast<v1::DockEndCause>(causes->value(i)->number());
    const DockEndCause cause = DockEndCauseFromProto(code);
    if (code == v1::DOCK_END_CAUSE_UNSPECIFIED) {
      EXPECT_EQ(cause, DockEndCause::kNone);
      continue;
    }
    EXPECT_NE(cause, DockEndCause::kNone) << causes->value(i)->name();
    EXPECT_EQ(DockEndCauseToProto(cause), code) << causes->value(i)->name();
    // The name of the code is the proto's, lower case, without its prefix.
    std::string name = causes->value(i)->name().substr(std::string("DOCK_END_CAUSE_").size());
    for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    EXPECT_EQ(DockEndCauseName(cause), name);
  }
  EXPECT_EQ(DockEndCauseToProto(DockEndCause::kNone), v1::DOCK_END_CAUSE_UNSPECIFIED);
}

TEST(DockingAdapterTest, StateChangeCarriesItsCause) {
  const v1::DockResponse r = DockingEventToProto(DockingStateChange{
      DockingState::kAborted, DockEndCause::kPalletNotFound, "pallet not found after 3", 12.5});
  ASSERT_TRUE(r.has_state());
  EXPECT_EQ(r.state().state(), v1::DOCK_STATE_ABORTED);
  EXPECT_EQ(r.state().cause(), v1::DOCK_END_CAUSE_PALLET_NOT_FOUND);
  EXPECT_EQ(r.state().reason(), "pallet not found after 3");
  EXPECT_EQ(r.state().stamp(), 12.5);
  const v1::DockResponse following =
      DockingEventToProto(DockingStateChange{DockingState::kFollowing, DockEndCause::kNone, "", 1});
  EXPECT_EQ(following.state().cause(), v1::DOCK_END_CAUSE_UNSPECIFIED);
}

TEST(DockingAdapterTest, CommandFieldsAreCopied) {
  DockingCommand c;
  c.sequence = 42;
  c.stamp = 3.25;
  c.estimate = {1.0, 2.0, 0.5, 0.1};
  c.curvature = -0.2;
  c.speed = 0.4;
  c.lateral_error = 0.003;
  c.heading_error = -0.01;
  c.remaining = 1.75;
  c.state = DockingState::kFinalApproach;
  c.path_id = 7;
  const v1::DockResponse r = DockingEventToProto(c);
  ASSERT_TRUE(r.has_command());
  const v1::DockCommand& out = r.command();
  EXPECT_EQ(out.sequence(), 42u);
  EXPECT_EQ(out.stamp(), 3.25);
  EXPECT_EQ(out.estimate().x(), 1.0);
  EXPECT_EQ(out.estimate().y(), 2.0);
  EXPECT_EQ(out.estimate().theta(), 0.5);
  EXPECT_EQ(out.estimate().kappa(), 0.1);
  EXPECT_EQ(out.curvature(), -0.2);
  EXPECT_EQ(out.speed(), 0.4);
  EXPECT_EQ(out.lateral_error(), 0.003);
  EXPECT_EQ(out.heading_error(), -0.01);
  EXPECT_EQ(out.remaining(), 1.75);
  EXPECT_EQ(out.state(), v1::DOCK_STATE_FINAL_APPROACH);
  EXPECT_EQ(out.path_id(), 7u);
}

// A localization that failed (no answer) says why as the result's reason;
// one that found the pallet carries its pose, the pallet in the odometry
// frame and whether it was applied.
TEST(DockingAdapterTest, Localizations) {
  DockingLocalization failed;
  failed.scan_stamp = 2.0;
  failed.result = Status::InvalidArgument("vision: calibration does not match the image");
  v1::DockResponse r = DockingEventToProto(failed);
  ASSERT_TRUE(r.has_localization());
  EXPECT_FALSE(r.localization().result().accepted());
  EXPECT_EQ(r.localization().result().reason(), "vision: calibration does not match the image");
  EXPECT_FALSE(r.localization().has_pallet_in_odometry());
  EXPECT_EQ(r.localization().scan_stamp(), 2.0);

  LocalizeResult found;
  found.accepted = true;
  LocalizedPallet pallet;
  pallet.pose = {2.5, -0.1, 0.05};
  found.pallets.push_back(pallet);
  found.diagnostics.points = 321;
  DockingLocalization fix;
  fix.initial = true;
  fix.result = found;
  fix.pallet_in_odometry = Pose2d{3.0, 0.2, 0.1};
  fix.applied = true;
  r = DockingEventToProto(fix);
  ASSERT_TRUE(r.localization().result().accepted());
  ASSERT_EQ(r.localization().result().pallets_size(), 1);
  EXPECT_EQ(r.localization().result().pallets(0).pose().x(), 2.5);
  EXPECT_EQ(r.localization().result().pallets(0).pose().y(), -0.1);
  EXPECT_EQ(r.localization().pallet_in_odometry().x(), 3.0);
  EXPECT_EQ(r.localization().pallet_in_odometry().theta(), 0.1);
  EXPECT_TRUE(r.localization().initial());
  EXPECT_TRUE(r.localization().applied());
  EXPECT_EQ(r.localization().diagnostics().points(), 321);
}

// A straight 1 m path is sampled every 5 cm: 21 samples from (0, 0) to
// (1, 0), each with the profile's speed there, and the path's id.
TEST(DockingAdapterTest, PathIsSampledEveryFiveCentimetres) {
  auto path = std::make_shared<DockingPath>();
  path->id = 99;
  path->path = Path({0.0, 0.0, 0.0, 0.0}, {CurvatureSegment{0.0, 0.0, 0.0, 0.0, 1.0}});
  path->goal = {1.0, 0.0, 0.0, 0.0};
  const StatusOr<VelocityProfile> profile =
      VelocityProfile::Compute(path->path, VelocityProfileOptions{});
  ASSERT_TRUE(profile.ok());
  path->profile = *profile;
  const v1::DockResponse r = DockingEventToProto(DockingPathAnnouncement{path});
  ASSERT_TRUE(r.has_path());
  EXPECT_EQ(r.path_id(), 99u);
  ASSERT_EQ(r.path().samples_size(), 21);
  for (int i = 0; i < 21; ++i) {
    const v1::PathSample& s = r.path().samples(i);
    EXPECT_NEAR(s.s(), 0.05 * i, 1e-9);
    EXPECT_NEAR(s.x(), 0.05 * i, 1e-9);
    EXPECT_NEAR(s.y(), 0.0, 1e-12);
    EXPECT_NEAR(s.speed(), profile->SpeedAt(0.05 * i), 1e-9);
  }
  EXPECT_EQ(r.path().samples(20).speed(), 0.0);  // stopped at the goal
  EXPECT_NEAR(r.path().duration(), profile->Duration(), 1e-9);
}

}  // namespace
}  // namespace palletdock
