// The token bucket and the per-truck table, on a clock the test moves.
#include "server/rate_limiter.h"

#include <gtest/gtest.h>

#include <string>

namespace palletdock::server {
namespace {

TEST(TokenBucketTest, BurstThenOneTokenPerPeriod) {
  TokenBucket bucket(/*rate=*/2.0, /*burst=*/3.0, /*now=*/100.0);
  int taken = 0;
  for (int i = 0; i < 10; ++i) taken += bucket.TryTake(100.0);
  EXPECT_EQ(taken, 3);
  // 2 tokens per second: 0.49 s gives none yet, 0.5 s one.
  EXPECT_FALSE(bucket.TryTake(100.49));
  EXPECT_TRUE(bucket.TryTake(100.5));
  EXPECT_FALSE(bucket.TryTake(100.5));
  // Over 10 s at 20 takes per second, 2 per second get through (+ rounding).
  taken = 0;
  for (int i = 1; i <= 200; ++i) taken += bucket.TryTake(100.5 + 0.05 * i);
  EXPECT_EQ(taken, 20);
}

TEST(TokenBucketTest, IdleTimeRefillsNoMoreThanTheBurst) {
  TokenBucket bucket(1.0, 4.0, 0.0);
  for (int i = 0; i < 4; ++i) ASSERT_TRUE(bucket.TryTake(0.0));
  EXPECT_FALSE(bucket.FullAt(3.9));
  EXPECT_TRUE(bucket.FullAt(4.0));
  int taken = 0;
  for (int i = 0; i < 10; ++i) taken += bucket.TryTake(1000.0);
  EXPECT_EQ(taken, 4);
}

TEST(TokenBucketTest, ClockGoingBackNeitherRefillsNorDrains) {
  TokenBucket bucket(1.0, 2.0, 10.0);
  ASSERT_TRUE(bucket.TryTake(10.0));
  ASSERT_TRUE(bucket.TryTake(10.0));
  EXPECT_FALSE(bucket.TryTake(5.0));
  EXPECT_FALSE(bucket.TryTake(10.5));
  EXPECT_TRUE(bucket.TryTake(11.0));
}

TEST(TruckRateLimiterTest, EachTruckHasItsOwnBucket) {
  double now = 0.0;
  TruckRateLimiter limiter({1.0, 2.0}, [&] { return now; });
  EXPECT_TRUE(limiter.Admit("a"));
  EXPECT_TRUE(limiter.Admit("a"));
  EXPECT_FALSE(limiter.Admit("a"));
  EXPECT_TRUE(limiter.Admit("b"));
  EXPECT_TRUE(limiter.Admit("b"));
  EXPECT_FALSE(limiter.Admit("b"));
  now = 1.0;
  EXPECT_TRUE(limiter.Admit("a"));
  EXPECT_FALSE(limiter.Admit("a"));
}

TEST(TruckRateLimiterTest, DisabledLimitAdmitsEverythingAndTracksNothing) {
  TruckRateLimiter limiter({0.0, 0.0}, [] { return 0.0; });
  for (int i = 0; i < 1000; ++i) ASSERT_TRUE(limiter.Admit("a"));
  EXPECT_EQ(limiter.tracked(), 0u);
}

TEST(TruckRateLimiterTest, IdleTrucksAreForgottenSoTheTableStaysBounded) {
  double now = 0.0;
  // Refills in burst / rate = 2 s.
  TruckRateLimiter limiter({5.0, 10.0}, [&] { return now; });
  // 10000 trucks, each seen once, one every millisecond (10 s in all).
  size_t most = 0;
  for (int i = 0; i < 10000; ++i) {
    now = 0.001 * i;
    limiter.Admit("truck-" + std::to_string(i));
    most = std::max(most, limiter.tracked());
  }
  // Only trucks of the last two refill times (4 s = 4000 trucks) can be held.
  EXPECT_LE(most, 4001u);
  now += 100.0;
  limiter.Admit("late");
  EXPECT_EQ(limiter.tracked(), 1u);
}

TEST(TruckRateLimiterTest, ForgettingAnIdleTruckDoesNotGiveABusyOneMoreTokens) {
  double now = 0.0;
  TruckRateLimiter limiter({1.0, 2.0}, [&] { return now; });
  int admitted = 0;
  // A busy truck asking 10 times a second for 20 s, while others come and go
  // (and sweeps run): it gets its burst plus one per second, no more.
  for (int i = 0; i < 200; ++i) {
    now = 0.1 * i;
    admitted += limiter.Admit("busy");
    limiter.Admit("other-" + std::to_string(i));
  }
  EXPECT_GE(admitted, 2 + 19);
  EXPECT_LE(admitted, 2 + 20);
}

TEST(RateLimitMessageTest, NamesTheTruckTheKeyAndTheLimit) {
  const std::string m = RateLimitMessage("t7", "rate_limits.requests", {2.5, 10.0});
  EXPECT_NE(m.find("'t7'"), std::string::npos) << m;
  EXPECT_NE(m.find("rate_limits.requests"), std::string::npos) << m;
  EXPECT_NE(m.find("2.5/s, burst 10"), std::string::npos) << m;
}

}  // namespace
}  // namespace palletdock::server
