#include "core/planning/approach_corridor.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/geometry/angle.h"

namespace palletdock {
namespace {

// Defaults before a EUR pallet's 0.8 m face, by hand: the control point stops
// 0.3 m out, the straight begins 0.3 + 0.8 = 1.1 m out; the forks are 0.8 m
// wide, the truck 1.05 m (half 0.525).
TEST(ApproachCorridorTest, DefaultsBeforeAEurFace) {
  const StatusOr<ApproachCorridor> c =
      ComputeApproachCorridor(0.8, TruckDimensions{}, DockingGoalOptions{});
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_DOUBLE_EQ(c->near.min_x, -0.3);
  EXPECT_DOUBLE_EQ(c->near.max_x, 0.0);
  EXPECT_DOUBLE_EQ(c->near.half_width, 0.4);
  EXPECT_DOUBLE_EQ(c->far.min_x, -1.1);
  EXPECT_DOUBLE_EQ(c->far.max_x, -0.3);
  EXPECT_DOUBLE_EQ(c->far.half_width, 0.525);
  EXPECT_DOUBLE_EQ(c->Depth(), 1.1);

  EXPECT_TRUE(c->Contains({-0.1, 0.39}));    // before the face, within the forks
  EXPECT_FALSE(c->Contains({-0.1, 0.45}));   // beside the forks, where the truck is not yet
  EXPECT_TRUE(c->Contains({-0.7, 0.45}));    // the truck's body passes there
  EXPECT_TRUE(c->Contains({-1.05, -0.52}));  // its corner
  EXPECT_FALSE(c->Contains({-0.7, 0.53}));   // just beside the truck
  EXPECT_FALSE(c->Contains({-1.15, 0.0}));   // before the straight begins
  EXPECT_FALSE(c->Contains({0.05, 0.0}));    // inside the pallet
}

// The corridor's outer end is where ComputeDockingGoal starts the straight,
// its inner end of the truck's part where the goal's entry posture stops.
TEST(ApproachCorridorTest, EndsWhereTheDockingGoalPutsTheStraight) {
  DockingGoalOptions docking;
  docking.standoff = 0.45;
  docking.final_approach_length = 1.2;
  TruckDimensions truck;
  truck.width = 1.3;
  const StatusOr<ApproachCorridor> c = ComputeApproachCorridor(1.2, truck, docking);
  ASSERT_TRUE(c.ok());
  const Pose2d entry{2.0, -1.0, DegToRad(30.0)};
  const StatusOr<DockingGoal> goal = ComputeDockingGoal(entry, docking);
  ASSERT_TRUE(goal.ok());
  const Eigen::Vector2d start =
      entry.InverseTransform({goal->approach_start.x, goal->approach_start.y});
  const Eigen::Vector2d stop = entry.InverseTransform({goal->entry.x, goal->entry.y});
  EXPECT_NEAR(start.x(), c->far.min_x, 1e-12);
  EXPECT_NEAR(start.y(), 0.0, 1e-12);
  EXPECT_NEAR(stop.x(), c->far.max_x, 1e-12);
  EXPECT_NEAR(stop.x(), c->near.min_x, 1e-12);
  EXPECT_DOUBLE_EQ(c->far.min_x, -1.65);
  EXPECT_DOUBLE_EQ(c->far.half_width, 0.65);
  EXPECT_DOUBLE_EQ(c->near.half_width, 0.6);

  // Corners in the LIDAR frame: the far rectangle's first corner by hand.
  const auto corners = c->far.CornersAt(entry);
  const double cs = std::cos(entry.theta), sn = std::sin(entry.theta);
  EXPECT_NEAR(corners[0].x(), 2.0 + (-1.65) * cs - (-0.65) * sn, 1e-12);
  EXPECT_NEAR(corners[0].y(), -1.0 + (-1.65) * sn + (-0.65) * cs, 1e-12);
}

TEST(ApproachCorridorTest, NoStraightOrNoStandoffLeavesThatPartEmpty) {
  DockingGoalOptions docking;
  docking.final_approach_length = 0.0;
  StatusOr<ApproachCorridor> c = ComputeApproachCorridor(0.8, TruckDimensions{}, docking);
  ASSERT_TRUE(c.ok());
  EXPECT_FALSE(c->Contains({-0.5, 0.0}));
  EXPECT_TRUE(c->Contains({-0.2, 0.0}));
  docking.standoff = -0.2;  // the control point ends 0.2 m inside the pallet
  docking.final_approach_length = 0.8;
  c = ComputeApproachCorridor(0.8, TruckDimensions{}, docking);
  ASSERT_TRUE(c.ok());
  EXPECT_DOUBLE_EQ(c->far.min_x, -0.6);
  EXPECT_DOUBLE_EQ(c->far.max_x, 0.0);
  EXPECT_FALSE(c->near.Contains({0.0, 0.0}));
}

TEST(ApproachCorridorTest, BadOptionsNameTheField) {
  TruckDimensions truck;
  truck.width = std::nan("");
  StatusOr<ApproachCorridor> c = ComputeApproachCorridor(0.8, truck, DockingGoalOptions{});
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("truck.width"), std::string::npos);
  c = ComputeApproachCorridor(-1.0, TruckDimensions{}, DockingGoalOptions{});
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("face_width"), std::string::npos);
  DockingGoalOptions docking;
  docking.final_approach_length = -1.0;
  c = ComputeApproachCorridor(0.8, TruckDimensions{}, docking);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("docking.final_approach_length"), std::string::npos);
}

}  // namespace
}  // namespace palletdock
