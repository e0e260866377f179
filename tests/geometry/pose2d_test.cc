#include "core/geometry/pose2d.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/geometry/angle.h"

namespace palletdock {
namespace {

TEST(AngleTest, NormalizesToHalfOpenInterval) {
  EXPECT_DOUBLE_EQ(NormalizeAngle(kPi), kPi);
  EXPECT_DOUBLE_EQ(NormalizeAngle(-kPi), kPi);
  EXPECT_NEAR(NormalizeAngle(3 * kPi + 0.1), -kPi + 0.1, 1e-12);
  EXPECT_NEAR(NormalizeAngle(-0.25), -0.25, 1e-15);
}

// The in-range shortcut must give what std::remainder gives, bit for bit,
// on both sides of the interval's ends and far out.
TEST(AngleTest, AgreesWithTheRemainderEverywhere) {
  for (double a = -20.0; a <= 20.0; a += 0.0137) {
    double expected = std::remainder(a, 2.0 * kPi);
    if (expected <= -kPi) expected += 2.0 * kPi;
    EXPECT_EQ(NormalizeAngle(a), expected) << a;
  }
  for (const double a : {kPi, -kPi, std::nextafter(kPi, 4.0), std::nextafter(-kPi, -4.0),
                         std::nextafter(kPi, 0.0), std::nextafter(-kPi, 0.0)}) {
    double expected = std::remainder(a, 2.0 * kPi);
    if (expected <= -kPi) expected += 2.0 * kPi;
    EXPECT_EQ(NormalizeAngle(a), expected) << a;
    EXPECT_GT(NormalizeAngle(a), -kPi);
    EXPECT_LE(NormalizeAngle(a), kPi);
  }
}

TEST(Pose2dTest, TransformMatchesHandComputation) {
  const Pose2d pose{1.0, 2.0, kPi / 2};
  const Eigen::Vector2d p = pose.Transform({1.0, 0.0});
  EXPECT_NEAR(p.x(), 1.0, 1e-12);
  EXPECT_NEAR(p.y(), 3.0, 1e-12);
  const Eigen::Vector2d back = pose.InverseTransform(p);
  EXPECT_NEAR(back.x(), 1.0, 1e-12);
  EXPECT_NEAR(back.y(), 0.0, 1e-12);
}

// PoseTransform caches the sine and cosine; its results must be Pose2d's own.
TEST(Pose2dTest, PoseTransformGivesPose2dsResultsExactly) {
  for (int k = 0; k < 200; ++k) {
    const Pose2d pose{0.37 * k - 30.0, 11.0 - 0.11 * k, 0.0731 * k - 7.0};
    const PoseTransform transform(pose);
    const Eigen::Vector2d p(1.3 - 0.021 * k, 0.017 * k - 2.0);
    EXPECT_EQ(transform.Transform(p), pose.Transform(p)) << k;
    EXPECT_EQ(transform.InverseTransform(p), pose.InverseTransform(p)) << k;
  }
}

TEST(Pose2dTest, ComposeWithInverseIsIdentity) {
  const Pose2d pose{0.3, -1.2, 2.9};
  const Pose2d id = Compose(pose, pose.Inverse());
  EXPECT_NEAR(id.x, 0.0, 1e-12);
  EXPECT_NEAR(id.y, 0.0, 1e-12);
  EXPECT_NEAR(id.theta, 0.0, 1e-12);
}

TEST(Pose2dTest, ComposeAppliesChildInParentFrame) {
  const Pose2d a{1.0, 0.0, kPi / 2}, b{2.0, 0.0, kPi / 2};
  const Pose2d c = Compose(a, b);
  EXPECT_NEAR(c.x, 1.0, 1e-12);
  EXPECT_NEAR(c.y, 2.0, 1e-12);
  EXPECT_NEAR(c.theta, kPi, 1e-12);
}

}  // namespace
}  // namespace palletdock
