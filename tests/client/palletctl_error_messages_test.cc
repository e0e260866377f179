// The messages a new user meets when a file or a flag is not what palletctl
// and palletdockd expect (issue 29's list): each names the value, the field
// and what to do, and the small things are said one way everywhere.
#include <gtest/gtest.h>
#include <signal.h>

#include <cmath>
#include <string>

#include "core/geometry/angle.h"
#include "core/model/builtin_models.h"
#include "palletdock/v1/planning.pb.h"
#include "proto/convert/json_io.h"
#include "proto/convert/request_files.h"
#include "tests/client/palletctl_runner.h"
#include "tests/server/server_process.h"

namespace palletdock {
namespace {

constexpr Pose2d kTruth{2.5, 0.1, 0.2};

class PalletctlErrorMessagesTest : public PalletctlTest {
 protected:
  // A euro pallet at kTruth, the scan's lengths multiplied by `unit_factor`.
  std::string PalletRequest(const std::string& name, double unit_factor = 1.0) {
    LocalizeRequest request;
    request.scans = {
        CastScan(BuiltinModel("euro")->SegmentsAt(kTruth), -kPi / 2, DegToRad(0.5), 361)};
    for (double& r : request.scans[0].ranges) r *= unit_factor;
    request.scans[0].range_min *= unit_factor;
    request.scans[0].range_max *= unit_factor;
    request.prior = Pose2d{kTruth.x - 0.1, kTruth.y, kTruth.theta};
    return Write(name, LocalizeRequestToJson(request, "euro"));
  }

  // `request`'s text with its first `field` value replaced by `value`.
  std::string WithField(const std::string& name, const std::string& field,
                        const std::string& value) {
    std::string text = ReadAll(PalletRequest("base.json"));
    const size_t at = text.find("\"" + field + "\":") + field.size() + 3;
    text.replace(at, text.find_first_of(",]}", at) - at, value);
    return Write(name, text);
  }
};

TEST_F(PalletctlErrorMessagesTest, ScanAllInMillimetresWarns) {
  const std::string request = PalletRequest("mm.json", 1000.0);
  const Outcome run = Palletctl("localize --local '" + request + "'");
  EXPECT_NE(run.err.find("scans[0].range_max: 30000 m, farther than any LIDAR reaches: the scan "
                         "looks like millimetres (ranges, range_min and range_max are metres: "
                         "divide them by 1000)"),
            std::string::npos)
      << run.err;
}

TEST_F(PalletctlErrorMessagesTest, AngleMinInDegreesGivesTheValueAndAsks) {
  const std::string request = WithField("deg.json", "angle_min", "-95");
  const Outcome run = Palletctl("localize --local '" + request + "'");
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_NE(run.err.find("scans[0].angle_min: -95 is not an angle in [-2 pi, 2 pi] rad "
                         "(degrees? -95 deg is -1.658063 rad)"),
            std::string::npos)
      << run.err;
}

TEST_F(PalletctlErrorMessagesTest, BareInfSaysWhatToWriteWithoutQuotingARewrite) {
  const std::string request = WithField("inf.json", "ranges", "[inf");
  const Outcome run = Palletctl("localize --local '" + request + "'");
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_NE(run.err.find(request + ": malformed JSON: 'inf' (line 1) is not a JSON number: use "
                                   "Infinity, -Infinity, NaN or null"),
            std::string::npos)
      << run.err;
  EXPECT_EQ(run.err.find("near '"), std::string::npos) << run.err;
}

TEST_F(PalletctlErrorMessagesTest, CurvatureLimitNamesTheFlagAndTheConfigKey) {
  const Outcome run = Palletctl("plan --local --goal 0.3,0.3,3.1,0");
  EXPECT_EQ(run.exit_status, 1);
  EXPECT_NE(run.err.find("the curvature limit (--max-curvature; palletdockd config key "
                         "planner.max_curvature)"),
            std::string::npos)
      << run.err;
  EXPECT_EQ(run.err.find("limits.max_curvature"), std::string::npos) << run.err;
}

TEST_F(PalletctlErrorMessagesTest, ABadLimitFlagIsNamedAsTheFlag) {
  for (const char* flag : {"--max-curvature", "--max-curvature-rate"}) {
    const Outcome run = Palletctl(std::string("plan --local --goal 1,0,0,0 ") + flag + " -1");
    EXPECT_EQ(run.exit_status, 2);
    EXPECT_NE(run.err.find(std::string(flag) + ": must be a positive number"), std::string::npos)
        << run.err;
    EXPECT_EQ(run.err.find("limits."), std::string::npos) << run.err;
  }
}

TEST_F(PalletctlErrorMessagesTest, PalletHeadingIsReportedInMinusPiToPi) {
  const Outcome run = Palletctl("plan --local --pallet 3,0,3.5 --json");
  ASSERT_EQ(run.exit_status, 0) << run.err;
  v1::Path path;
  ASSERT_TRUE(JsonToMessage(run.out, &path).ok()) << run.out;
  EXPECT_NEAR(path.goal().theta(), 3.5 - 2.0 * kPi, 1e-9) << run.out;
}

TEST_F(PalletctlErrorMessagesTest, NeitherLocalNorServerIsOneLineAndAPointer) {
  const std::string request = PalletRequest("r.json");
  for (const std::string& command :
       {"localize '" + request + "'", std::string("plan --goal 1,0,0,0")}) {
    const Outcome run = Palletctl(command);
    EXPECT_EQ(run.exit_status, 2);
    EXPECT_EQ(Lines(run.err).size(), 1u) << run.err;
    EXPECT_NE(run.err.find("--help)"), std::string::npos) << run.err;
    EXPECT_EQ(run.err.find("usage:"), std::string::npos) << run.err;
  }
}

TEST_F(PalletctlErrorMessagesTest, MisspelledCommandGetsASuggestion) {
  const Outcome run = Palletctl("localise x.json");
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_EQ(run.err,
            "palletctl: unknown command 'localise'; did you mean 'localize'? (see palletctl "
            "--help)\n");
}

TEST_F(PalletctlErrorMessagesTest, SimulateScanSeedDefaultsToOne) {
  const Outcome run = Palletctl("simulate-scan --kind clean --out '" + (dir_ / "s").string() + "'");
  ASSERT_EQ(run.exit_status, 0) << run.err;
  EXPECT_NE(ReadAll(dir_ / "s" / "scene-0001.truth.json").find("\"seed\":\"1\""),
            std::string::npos);
  EXPECT_NE(Palletctl("simulate-scan --help").out.find("(default 1)"), std::string::npos);
}

TEST_F(PalletctlErrorMessagesTest, CalibrateHelpExplainsColour) {
  EXPECT_NE(
      Palletctl("calibrate --help").out.find("colour: fits the colour filter's pallet colour"),
      std::string::npos);
}

// Against a real palletdockd: its metrics port given as --server, and a
// recorded docking replayed (plain state names, millimetres as simulate-dock).
TEST_F(PalletctlErrorMessagesTest, AgainstAServer) {
  testing::ServerProcess server;
  std::string error;
  ASSERT_TRUE(server.Start({}, &error)) << error;
  const std::string metrics = "127.0.0.1:" + std::to_string(server.metrics_port());
  // The server names the request's field; plan names its flag, as --local.
  for (const auto& [flags, named] :
       {std::pair<std::string, std::string>{"--goal 0.3,0.3,3.1,0",
                                            "above the curvature limit (--max-curvature; "
                                            "palletdockd config key planner.max_curvature) 3 1/m"},
        {"--goal 3,0.8,0.4,0 --max-curvature-rate 0.01",
         "above the curvature rate limit (--max-curvature-rate; palletdockd config key "
         "planner.max_curvature_rate) 0.01 1/m^2"}}) {
    const Outcome infeasible = Palletctl("plan --server " + server.address() + " " + flags);
    EXPECT_EQ(infeasible.exit_status, 1) << infeasible.err;
    EXPECT_NE(infeasible.err.find(named), std::string::npos) << infeasible.err;
    EXPECT_EQ(infeasible.err.find("vehicle."), std::string::npos) << infeasible.err;
  }
  const Outcome wrong =
      Palletctl("localize --server " + metrics + " '" + PalletRequest("r.json") + "'");
  EXPECT_EQ(wrong.exit_status, 1);
  EXPECT_NE(
      wrong.err.find("something answered at " + metrics + ", but not gRPC: the metrics port?"),
      std::string::npos)
      << wrong.err;

  const std::string log = (dir_ / "dock.log").string();
  const Outcome dock =
      Palletctl("dock --simulate --server " + server.address() + " --record '" + log + "'");
  ASSERT_EQ(dock.exit_status, 0) << dock.out << dock.err;
  EXPECT_NE(dock.out.find("final error: longitudinal "), std::string::npos) << dock.out;
  EXPECT_NE(dock.out.find(" mm, lateral "), std::string::npos) << dock.out;
  const Outcome replay = Palletctl("dock --server " + server.address() + " --replay '" + log + "'");
  EXPECT_NE(replay.out.find("state following"), std::string::npos) << replay.out;
  EXPECT_EQ(replay.out.find("DOCK_STATE_"), std::string::npos) << replay.out;
  server.Stop(SIGTERM, 30.0);
}

TEST_F(PalletctlErrorMessagesTest, ServerConfigErrorPointsToOperations) {
  const std::string config = Write("bad.json", R"({"limits": {"max_stream": 3}})");
  const std::string err = (dir_ / "err.txt").string();
  const int status =
      std::system(("'" + std::string(PALLETDOCKD_PATH) + "' --listen 127.0.0.1:0 --config '" +
                   config + "' > /dev/null 2> '" + err + "'")
                      .c_str());
  EXPECT_EQ(WEXITSTATUS(status), 2);
  const std::string text = ReadAll(err);
  EXPECT_NE(text.find("limits.max_stream: unknown field"), std::string::npos) << text;
  EXPECT_NE(text.find("docs/operations.md"), std::string::npos) << text;
  EXPECT_EQ(text.find("formats.md"), std::string::npos) << text;
}

}  // namespace
}  // namespace palletdock
