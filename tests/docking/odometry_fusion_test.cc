#include "core/docking/odometry_fusion.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/common/random.h"
#include "core/geometry/angle.h"

namespace palletdock {
namespace {

// A vehicle driving an arc at 0.5 m/s, 0.2 1/m; its odometry overestimates
// the distance by 2 % and turns 1 % less than the truth (slip the encoders
// do not see), so odometry and truth part steadily.
struct Drive {
  static constexpr double kSpeed = 0.5, kCurvature = 0.2;
  static Pose2d Truth(double t) { return Arc(kSpeed * t, kCurvature); }
  static Pose2d Odometry(double t) { return Arc(1.02 * kSpeed * t, 0.99 * kCurvature / 1.02); }
  static Pose2d Arc(double s, double kappa) {
    return {std::sin(kappa * s) / kappa, (1.0 - std::cos(kappa * s)) / kappa, kappa * s};
  }
};

double Distance(const Pose2d& a, const Pose2d& b) { return std::hypot(a.x - b.x, a.y - b.y); }

TEST(OdometryFusionTest, WithoutFixesTheEstimateIsTheOdometry) {
  OdometryFusion fusion;
  fusion.AddOdometry(0.0, {1.0, 2.0, 0.3});
  fusion.AddOdometry(0.1, {1.1, 2.0, 0.3});
  EXPECT_NEAR(fusion.Estimate().x, 1.1, 1e-12);
  EXPECT_NEAR(fusion.Estimate().y, 2.0, 1e-12);
  ASSERT_TRUE(fusion.OdometryAt(0.05).has_value());
  EXPECT_NEAR(fusion.OdometryAt(0.05)->x, 1.05, 1e-12);
  EXPECT_FALSE(fusion.OdometryAt(0.2).has_value());   // not yet read
  EXPECT_FALSE(fusion.OdometryAt(-6.0).has_value());  // before the history
}

// The fix of a scan taken at t but fitted and applied 0.3 s later is
// compared with the estimate at t: a full-gain fix makes the estimate the
// truth, carried forward by the (here exact over 0.3 s) odometry since.
TEST(OdometryFusionTest, ALateFixIsAppliedAtItsStampAndCarriedForward) {
  OdometryFusionOptions options;
  options.position_gain = 1.0;
  options.heading_gain = 1.0;
  OdometryFusion fusion(options);
  const double dt = 0.02;
  for (int k = 0; k <= 200; ++k) fusion.AddOdometry(k * dt, Drive::Odometry(k * dt));
  const double now = 200 * dt, scan = now - 0.3;
  // Odometry has drifted by about 2 % of the 2 m driven.
  ASSERT_GT(Distance(fusion.Estimate(), Drive::Truth(now)), 0.03);
  ASSERT_TRUE(fusion.ApplyFix(scan, Drive::Truth(scan)).applied());
  // What is left is the odometry's error over the last 0.3 s (2 % of 0.15 m).
  EXPECT_LT(Distance(fusion.Estimate(), Drive::Truth(now)), 0.004);
  EXPECT_LT(std::abs(AngleDifference(fusion.Estimate().theta, Drive::Truth(now).theta)), 0.001);
  // The estimate at the scan's stamp is the fix itself.
  EXPECT_LT(Distance(*fusion.EstimateAt(scan), Drive::Truth(scan)), 1e-9);
}

// The bias the stream had: comparing each fix with the latest odometry
// instead of the odometry of its scan leaves the estimate ahead of the
// truth by about speed times the delay; at the stamp there is none.
TEST(OdometryFusionTest, FixesAtTheirStampLeaveNoLagBias) {
  const double dt = 0.02, delay = 0.1;
  auto run = [&](bool at_stamp) {
    OdometryFusion fusion;  // gains 0.3 and 0.15
    double error = 0.0;
    for (int k = 0; k <= 500; ++k) {
      const double t = k * dt;
      fusion.AddOdometry(t, Drive::Truth(t));  // odometry without error here
      if (k % 25 == 0 && t >= delay) {
        const double scan = t - delay;
        fusion.ApplyFix(at_stamp ? scan : t, Drive::Truth(scan));
      }
      error = Distance(fusion.Estimate(), Drive::Truth(t));
    }
    return error;
  };
  EXPECT_LT(run(true), 1e-9);
  EXPECT_GT(run(false), 0.5 * Drive::kSpeed * delay);
}

TEST(OdometryFusionTest, TheDriftRateLearnsASteadyHeadingDrift) {
  OdometryFusionOptions options;
  options.drift_gain = 0.01;
  OdometryFusion fusion(options);
  const double drift = 0.01;  // rad/s the odometry heading loses
  Rng rng(3);
  for (int k = 0; k <= 3000; ++k) {
    const double t = k * 0.01;
    fusion.AddOdometry(t, {0.0, 0.0, -drift * t});
    if (k % 10 == 0 && k > 0) fusion.ApplyFix(t, {0.0, 0.0, rng.Normal(0.0, 0.005)});
  }
  EXPECT_NEAR(fusion.drift_rate(), drift, 0.3 * drift);
  EXPECT_LT(std::abs(fusion.Estimate().theta), 0.004);
}

TEST(OdometryFusionTest, AJumpOrAStaleFixIsRefused) {
  OdometryFusionOptions options;
  options.max_position_jump = 0.1;
  options.max_heading_jump = 0.1;
  options.history = 1.0;
  OdometryFusion fusion(options);
  for (int k = 0; k <= 200; ++k) fusion.AddOdometry(k * 0.02, {0.02 * k, 0.0, 0.0});
  EXPECT_EQ(fusion.ApplyFix(4.0, {4.0, 0.2, 0.0}).kind, FixOutcome::Kind::kRejectedJump);
  EXPECT_EQ(fusion.ApplyFix(4.0, {4.0, 0.0, 0.2}).kind, FixOutcome::Kind::kRejectedJump);
  EXPECT_EQ(fusion.ApplyFix(2.0, {2.0, 0.0, 0.0}).kind, FixOutcome::Kind::kRejectedStale);
  EXPECT_EQ(fusion.ApplyFix(4.5, {4.5, 0.0, 0.0}).kind, FixOutcome::Kind::kRejectedStale);
  EXPECT_NEAR(fusion.Estimate().y, 0.0, 1e-12);
  const FixOutcome applied = fusion.ApplyFix(3.5, {3.5, 0.05, 0.0});
  EXPECT_TRUE(applied.applied());
  EXPECT_NEAR(applied.dy, 0.05, 1e-12);
  EXPECT_NEAR(fusion.Estimate().y, 0.3 * 0.05, 1e-12);
}

TEST(OdometryFusionTest, OptionsNameTheBadField) {
  OdometryFusionOptions options;
  options.drift_gain = 0.5;
  std::string error;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("drift_gain"), std::string::npos);
  EXPECT_TRUE(OdometryFusionOptions().IsValid(&error));
}

}  // namespace
}  // namespace palletdock
