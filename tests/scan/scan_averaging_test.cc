#include "core/scan/scan_averaging.h"

#include <gtest/gtest.h>

#include <cmath>

namespace palletdock {
namespace {

LaserScan ScanWith(std::vector<double> ranges) {
  LaserScan s;
  s.angle_min = 0.0;
  s.angle_increment = 0.01;
  s.range_min = 0.05;
  s.range_max = 30.0;
  s.ranges = std::move(ranges);
  return s;
}

TEST(ScanAveragingTest, MeanOfReturnsBeamByBeam) {
  const auto avg =
      AverageScans({ScanWith({1.00, 2.00}), ScanWith({1.02, 2.02}), ScanWith({1.01, 2.01})});
  ASSERT_TRUE(avg.ok());
  EXPECT_NEAR(avg->ranges[0], 1.01, 1e-12);
  EXPECT_NEAR(avg->ranges[1], 2.01, 1e-12);
  EXPECT_EQ(avg->return_count[0], 3);
}

TEST(ScanAveragingTest, BeamCountsOnlyWhenMostScansReturnedIt) {
  const auto avg = AverageScans(
      {ScanWith({1.0, NAN}), ScanWith({NAN, NAN}), ScanWith({1.0, 2.0}), ScanWith({NAN, 2.0})});
  ASSERT_TRUE(avg.ok());
  // 2 of 4 is not a majority.
  EXPECT_FALSE(avg->IsReturn(0));
  EXPECT_FALSE(avg->IsReturn(1));
  const auto avg3 = AverageScans({ScanWith({1.0}), ScanWith({NAN}), ScanWith({1.0})});
  EXPECT_TRUE(avg3->IsReturn(0));
  EXPECT_EQ(avg3->return_count[0], 2);
}

TEST(ScanAveragingTest, MixedPixelFlickerIsLeftOut) {
  // A beam on a depth edge: mostly the near surface, once the far one.
  const auto avg = AverageScans(
      {ScanWith({2.00}), ScanWith({2.01}), ScanWith({2.60}), ScanWith({1.99}), ScanWith({2.00})});
  ASSERT_TRUE(avg.ok());
  EXPECT_NEAR(avg->ranges[0], 2.0, 1e-12);
  EXPECT_EQ(avg->return_count[0], 4);
}

TEST(ScanAveragingTest, InvalidInputIsReported) {
  EXPECT_FALSE(AverageScans({}).ok());
  ScanAveragingOptions bad;
  bad.outlier_gate = 0.0;
  EXPECT_FALSE(AverageScans({ScanWith({1.0})}, bad).ok());
  // Its own precondition: scans of other beam counts are an error, not a
  // read past the shorter one.
  EXPECT_FALSE(AverageScans({ScanWith({1.0, 2.0}), ScanWith({1.0})}).ok());
  EXPECT_FALSE(AverageScans({ScanWith({1.0}), ScanWith({1.0, 2.0})}).ok());
}

}  // namespace
}  // namespace palletdock
