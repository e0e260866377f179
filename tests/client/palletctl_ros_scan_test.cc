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

class PalletctlRosScanTest : public PalletctlTest {
 protected:
  // The first scan of kRosRequest as its text stands (rosbridge's nulls and
  // all): the object after "scans": [, its braces matched.
  static std::string FirstScanText() {
    const std::string text = ReadAll(kRosRequest);
    const size_t begin = text.find('{', text.find("\"scans\""));
    int depth = 0;
    for (size_t i = begin; i < text.size(); ++i) {
      depth += text[i] == '{' ? 1 : text[i] == '}' ? -1 : 0;
      if (depth == 0) return text.substr(begin, i + 1 - begin);
    }
    return "";
  }

  // localize --local --json of `request`: accepted at the scene's truth.
  void ExpectTruth(const std::string& request, Outcome* run) {
    v1::SceneTruth truth;
    ASSERT_TRUE(ReadJsonFile(kTruth, &truth).ok());
    *run = Palletctl("localize --local --json '" + request + "'");
    ASSERT_EQ(run->exit_status, 0) << run->err;
    v1::LocalizeResult result;
    ASSERT_TRUE(JsonToMessage(run->out, &result).ok()) << run->out;
    ASSERT_TRUE(result.accepted()) << run->out;
    EXPECT_NEAR(result.pose().x(), truth.pallets(0).x(), 0.03);
    EXPECT_NEAR(result.pose().y(), truth.pallets(0).y(), 0.03);
    EXPECT_NEAR(std::abs(AngleDifference(result.pose().theta(), truth.pallets(0).theta())), 0.0,
                DegToRad(2.0));
  }
};

// One LaserScan saved as the request file, as `ros2 topic echo` users and
// rosbridge clients save one: read as a one-scan request (the pallet then
// detected, no prior), and the same inside rosbridge's envelope.
TEST_F(PalletctlRosScanTest, BareLaserScanFileIsAOneScanRequest) {
  const std::string scan = FirstScanText();
  ASSERT_FALSE(scan.empty());
  Outcome run;
  ExpectTruth(Write("scan.json", scan), &run);
  EXPECT_NE(run.err.find("warning: " + (dir_ / "scan.json").string() +
                         ": a bare sensor_msgs/LaserScan message, taken as a one-scan request "
                         "without a prior"),
            std::string::npos)
      << run.err;
  ExpectTruth(
      Write("envelope.json", "{\"op\": \"publish\", \"topic\": \"/scan\", \"msg\": " + scan + "}"),
      &run);
  EXPECT_NE(run.err.find("a rosbridge envelope"), std::string::npos) << run.err;
  // Scans in envelopes inside a request, as the Python client takes them.
  ExpectTruth(Write("request.json", "{\"scans\": [{\"op\": \"publish\", \"msg\": " + scan + "}]}"),
              &run);
}

TEST_F(PalletctlRosScanTest, BadFieldOfABareScanNamesItAndWhatTheFileIs) {
  std::string scan = FirstScanText();
  const size_t at = scan.find("\"range_max\": ");
  scan.replace(at, scan.find(',', at) - at, "\"range_max\": -1");
  const std::string path = Write("scan.json", scan);
  const Outcome run = Palletctl("localize --local '" + path + "'");
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_NE(run.err.find(path + ": scans[0].range_max"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("(the file is a ROS LaserScan message, read as {\"scans\": [it]})"),
            std::string::npos)
      << run.err;
}

// ros2 topic echo prints YAML: not read, but said so, with a way out.
TEST_F(PalletctlRosScanTest, YamlScanGetsAHint) {
  const std::string path =
      Write("scan.yaml",
            "header:\n  stamp:\n    sec: 1\n    nanosec: 0\n  frame_id: laser\n"
            "angle_min: -1.57\nangle_max: 1.57\nranges:\n- 1.0\n- .inf\n---\n");
  const Outcome run = Palletctl("localize --local '" + path + "'");
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_NE(run.err.find("this looks like YAML (ros2 topic echo's output); palletctl reads JSON"),
            std::string::npos)
      << run.err;
}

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
