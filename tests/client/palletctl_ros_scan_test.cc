// palletctl localize on scans shaped as ROS publishes them
// (sensor_msgs/LaserScan through rosbridge), checked against the simulated
// scene's truth.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/geometry/angle.h"
#include "core/geometry/pose2d.h"
#include "palletdock/v1/localize.pb.h"
#include "palletdock/v1/sim.pb.h"
#include "proto/convert/json_io.h"
#include "tests/client/palletctl_runner.h"

namespace palletdock {
namespace {

// data/rosbridge-scene-clean.json holds the first three scans of
// deploy/examples/scene-clean.json as a ROS 2 driver would publish them and
// rosbridge would print them: a header with stamp {sec, nanosec} and
// frame_id, angle_max, time_increment, scan_time, every float rounded to
// float32, no-returns as null and an empty intensities list. Its truth is
// the scene's truth file.
constexpr char kRosRequest[] =
    PALLETDOCK_SOURCE_DIR "/tests/client/data/rosbridge-scene-clean.json";
constexpr char kTruth[] = PALLETDOCK_SOURCE_DIR "/deploy/examples/scene-clean.truth.json";

class PalletctlRosScanTest : public PalletctlTest {};

TEST_F(PalletctlRosScanTest, RosbridgeLaserScansLocalizeThePalletOfTheScene) {
  v1::SceneTruth truth;
  ASSERT_TRUE(ReadJsonFile(kTruth, &truth).ok());
  ASSERT_GE(truth.pallets_size(), 1);
  const Outcome run = Palletctl(std::string("localize --local --json '") + kRosRequest + "'");
  ASSERT_EQ(run.exit_status, 0) << run.err;
  v1::LocalizeResult result;
  ASSERT_TRUE(JsonToMessage(run.out, &result).ok()) << run.out;
  ASSERT_TRUE(result.accepted()) << run.out;
  EXPECT_NEAR(result.pose().x(), truth.pallets(0).x(), 0.03);
  EXPECT_NEAR(result.pose().y(), truth.pallets(0).y(), 0.03);
  EXPECT_NEAR(std::abs(AngleDifference(result.pose().theta(), truth.pallets(0).theta())), 0.0,
              DegToRad(2.0));
}

TEST_F(PalletctlRosScanTest, InconsistentAngleMaxIsBadInputNamingTheScan) {
  std::string text = ReadAll(kRosRequest);
  // The third scan claims twice its field of view.
  size_t at = 0;
  for (int i = 0; i < 3; ++i) at = text.find("\"angle_max\": ", at + 1);
  const size_t end = text.find(',', at);
  text.replace(at, end - at, "\"angle_max\": 4.97");
  const std::string request = Write("bad.json", text);
  const Outcome run = Palletctl("localize --local --json '" + request + "'");
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_NE(run.err.find(request + ": scans[2].angle_max: 4.97 rad, but angle_min + (n-1) * "
                                   "angle_increment = 1.658063 rad for the n = 761 ranges"),
            std::string::npos)
      << run.err;
}

}  // namespace
}  // namespace palletdock
