#include "client/palletctl/network_emulation.h"

#include <gtest/gtest.h>

#include <string>

namespace palletdock::palletctl {
namespace {

TEST(NetworkEmulationTest, DelaysStayWithinLatencyPlusMinusJitterAndKeepTheOrder) {
  NetworkEmulationOptions options;
  options.latency = 0.020;
  options.jitter = 0.010;
  DelayLine<int> line(options, 5);
  double min_delay = 1.0, max_delay = 0.0, previous = -1.0;
  for (int i = 0; i < 2000; ++i) {
    const double sent = 0.02 * i;
    ASSERT_TRUE(line.Push(sent, i, true));
    const std::optional<std::pair<double, int>> early = line.PopDue(sent + 0.0099);
    // In order: nothing overtakes, so the delay of a message is at least
    // the jitter-free lower bound.
    EXPECT_FALSE(early.has_value());
    const std::optional<std::pair<double, int>> item = line.PopDue(sent + 0.031);
    ASSERT_TRUE(item.has_value());
    EXPECT_EQ(item->second, i);
    EXPECT_GE(item->first, previous);
    previous = item->first;
    min_delay = std::min(min_delay, item->first - sent);
    max_delay = std::max(max_delay, item->first - sent);
  }
  EXPECT_GE(min_delay, 0.010 - 1e-12);
  EXPECT_LE(max_delay, 0.030 + 1e-12);
  // The whole band is used.
  EXPECT_LT(min_delay, 0.011);
  EXPECT_GT(max_delay, 0.029);
}

TEST(NetworkEmulationTest, BurstsAreDeliveredInOrderEvenWhenJitterWouldSwapThem) {
  NetworkEmulationOptions options;
  options.latency = 0.030;
  options.jitter = 0.030;
  DelayLine<int> line(options, 9);
  for (int i = 0; i < 100; ++i) line.Push(0.001 * i, i, false);
  int expected = 0;
  double last = -1.0;
  while (std::optional<std::pair<double, int>> item = line.PopDue(1.0)) {
    EXPECT_EQ(item->second, expected++);
    EXPECT_GE(item->first, last);
    last = item->first;
  }
  EXPECT_EQ(expected, 100);
}

TEST(NetworkEmulationTest, LosesAboutTheGivenShareOfDroppableMessagesOnly) {
  NetworkEmulationOptions options;
  options.loss = 0.1;
  DelayLine<int> line(options, 2);
  int delivered = 0;
  for (int i = 0; i < 10000; ++i) delivered += line.Push(0.0, i, true) ? 1 : 0;
  EXPECT_NEAR(line.lost(), 1000, 120);  // binomial sd 30
  EXPECT_EQ(delivered + line.lost(), 10000);
  for (int i = 0; i < 1000; ++i) EXPECT_TRUE(line.Push(0.0, i, false));
}

TEST(NetworkEmulationTest, OptionsNameTheBadValue) {
  NetworkEmulationOptions options;
  std::string error;
  EXPECT_TRUE(options.IsValid(&error));
  EXPECT_FALSE(options.active());
  options.latency = 0.01;
  options.jitter = 0.02;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("jitter"), std::string::npos);
  options.jitter = 0.0;
  options.loss = 1.0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("loss"), std::string::npos);
}

}  // namespace
}  // namespace palletdock::palletctl
