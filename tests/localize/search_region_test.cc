#include "core/localize/search_region.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/geometry/angle.h"

namespace palletdock {
namespace {

TEST(SearchRegionTest, ContainsByDistanceAndHeading) {
  const SearchRegion region{{1.0, 2.0, 3.0}, 0.5, 0.2};
  EXPECT_TRUE(region.Contains({1.0, 2.0, 3.0}));
  EXPECT_TRUE(region.Contains({1.29, 2.4, 3.1}));   // 0.49 m away
  EXPECT_FALSE(region.Contains({1.31, 2.4, 3.0}));  // just beyond the radius
  EXPECT_FALSE(region.Contains({1.0, 2.0, 3.21}));  // just beyond the angle
  // Headings wrap: 3.0 + 0.15 rad is past pi, written as its negative.
  EXPECT_TRUE(region.Contains({1.0, 2.0, 3.15 - 2.0 * kPi}));
  EXPECT_FALSE(region.Contains({1.0, 2.0, -3.0}));  // 0.28 rad the short way
}

TEST(SearchRegionTest, ClampMovesRadiallyAndClampsTheHeading) {
  const SearchRegion region{{0.0, 0.0, 0.0}, 1.0, 0.5};
  // (3, 4) is 5 m out along the 3-4-5 direction: clamped to (0.6, 0.8).
  const Pose2d p = region.Clamp({3.0, 4.0, 2.0});
  EXPECT_NEAR(p.x, 0.6, 1e-12);
  EXPECT_NEAR(p.y, 0.8, 1e-12);
  EXPECT_NEAR(p.theta, 0.5, 1e-12);
  EXPECT_TRUE(region.Contains(p));
  // Inside: unchanged.
  const Pose2d q = region.Clamp({0.2, -0.3, -0.4});
  EXPECT_DOUBLE_EQ(q.x, 0.2);
  EXPECT_DOUBLE_EQ(q.y, -0.3);
  EXPECT_NEAR(q.theta, -0.4, 1e-12);
  // The heading is clamped the short way round the centre heading.
  const SearchRegion turned{{0.0, 0.0, kPi - 0.1}, 1.0, 0.3};
  const Pose2d r = turned.Clamp({0.0, 0.0, -kPi + 0.5});  // 0.6 rad past the centre
  EXPECT_NEAR(AngleDifference(r.theta, kPi - 0.1), 0.3, 1e-12);
  // The whole turn (detection) keeps any heading.
  const SearchRegion all{{0.0, 0.0, 0.0}, 1.0, kPi};
  EXPECT_NEAR(all.Clamp({0.0, 0.0, 3.0}).theta, 3.0, 1e-12);
}

}  // namespace
}  // namespace palletdock
