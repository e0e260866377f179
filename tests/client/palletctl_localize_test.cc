// Runs the built palletctl binary on request files and checks what a user
// and a script see: exit status, stdout lines, stderr messages.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/geometry/angle.h"
#include "core/geometry/ray_cast.h"
#include "core/model/builtin_models.h"
#include "palletdock/v1/localize.pb.h"
#include "proto/convert/json_io.h"
#include "proto/convert/request_files.h"
#include "tests/client/palletctl_runner.h"

namespace palletdock {
namespace {

namespace fs = std::filesystem;

// A 180-degree, 0.5-degree scan of `segments`, noise free.
LaserScan CastScan(const std::vector<Segment2d>& segments) {
  return palletdock::CastScan(segments, -kPi / 2, DegToRad(0.5), 361);
}

class PalletctlLocalizeTest : public PalletctlTest {
 protected:
  // A request with a euro pallet at kTruth and a prior 0.2 m / 0.2 rad off.
  std::string PalletRequest(const std::string& name) {
    const PalletModel euro = *BuiltinModel("euro");
    LocalizeRequest request;
    request.scans = {CastScan(euro.SegmentsAt(kTruth))};
    request.prior = Pose2d{kTruth.x - 0.15, kTruth.y + 0.1, kTruth.theta - 0.2};
    return Write(name, LocalizeRequestToJson(request, "euro"));
  }

  // A request whose scan sees only a wall across the search window.
  std::string WallRequest(const std::string& name) {
    Segment2d wall{{2.8, -6.0}, {2.8, 6.0}, {-1.0, 0.0}};
    LocalizeRequest request;
    request.scans = {CastScan({wall})};
    request.prior = Pose2d{2.8, 0.0, 0.0};
    return Write(name, LocalizeRequestToJson(request, "euro"));
  }

  static constexpr Pose2d kTruth{2.5, 0.1, 0.2};
};

TEST_F(PalletctlLocalizeTest, JsonLinesForAcceptedAndRejectedRequests) {
  const std::string pallet = PalletRequest("pallet.json");
  const std::string wall = WallRequest("wall.json");
  const Outcome run = Palletctl("localize --local --json '" + pallet + "' '" + wall + "'");
  EXPECT_EQ(run.exit_status, 0) << run.err;
  const std::vector<std::string> lines = Lines(run.out);
  ASSERT_EQ(lines.size(), 2u) << run.out;

  v1::LocalizeResult first;
  ASSERT_TRUE(JsonToMessage(lines[0], &first).ok()) << lines[0];
  EXPECT_EQ(first.file(), pallet);
  ASSERT_TRUE(first.accepted()) << lines[0];
  EXPECT_NEAR(first.pose().x(), kTruth.x, 0.01);
  EXPECT_NEAR(first.pose().y(), kTruth.y, 0.01);
  EXPECT_NEAR(first.pose().theta(), kTruth.theta, DegToRad(0.5));
  EXPECT_EQ(first.covariance_size(), 9);
  EXPECT_GE(first.match_ratio(), 0.8);
  EXPECT_GE(first.pallets_size(), 1);
  EXPECT_TRUE(first.has_elapsed_ms());

  v1::LocalizeResult second;
  ASSERT_TRUE(JsonToMessage(lines[1], &second).ok()) << lines[1];
  EXPECT_EQ(second.file(), wall);
  EXPECT_FALSE(second.accepted()) << lines[1];
  EXPECT_FALSE(second.reason().empty());
  EXPECT_FALSE(second.has_pose());
}

TEST_F(PalletctlLocalizeTest, BadFilesExitTwoNamingFileAndFieldAndTheRestIsAnswered) {
  const std::string bad_field =
      Write("bad_field.json",
            R"({"scans": [{"angle_min": 0, "angle_increment": 0.1, "range_min": 0, "range_max": 9,
                     "ranges": [1], "foo": 1}]})");
  const std::string bad_prior =
      Write("bad_prior.json",
            R"({"scans": [{"angle_min": 0, "angle_increment": 0.1, "range_min": 0, "range_max": 9,
                     "ranges": [1]}], "prior": {"x": NaN, "y": 0, "theta": 0}})");
  const std::string missing = (dir_ / "missing.json").string();
  const std::string good = PalletRequest("good.json");
  const Outcome run = Palletctl("localize --local --json '" + bad_field + "' '" + bad_prior +
                                "' '" + missing + "' '" + good + "'");
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_NE(run.err.find(bad_field + ": scans[0].foo: unknown field"), std::string::npos)
      << run.err;
  EXPECT_NE(run.err.find(bad_prior + ": prior.x: "), std::string::npos) << run.err;
  EXPECT_NE(run.err.find(missing + ": no such file"), std::string::npos) << run.err;
  const std::vector<std::string> lines = Lines(run.out);
  ASSERT_EQ(lines.size(), 1u) << run.out;
  v1::LocalizeResult result;
  ASSERT_TRUE(JsonToMessage(lines[0], &result).ok());
  EXPECT_EQ(result.file(), good);
  EXPECT_TRUE(result.accepted());
}

TEST_F(PalletctlLocalizeTest, TableForPeople) {
  const std::string pallet = PalletRequest("pallet.json");
  const std::string wall = WallRequest("wall.json");
  const Outcome run = Palletctl("localize --local --seed 7 '" + pallet + "' '" + wall + "'");
  EXPECT_EQ(run.exit_status, 0) << run.err;
  const std::vector<std::string> lines = Lines(run.out);
  ASSERT_EQ(lines.size(), 3u) << run.out;
  EXPECT_EQ(lines[0].rfind("file", 0), 0u);
  for (const char* column : {"accepted", "x [m]", "y [m]", "theta [deg]", "match", "ms", "reason"})
    EXPECT_NE(lines[0].find(column), std::string::npos) << column;
  EXPECT_EQ(lines[1].rfind(pallet, 0), 0u);
  std::istringstream row(lines[1].substr(pallet.size()));
  std::string accepted;
  double x = 0, y = 0, theta_deg = 0;
  row >> accepted >> x >> y >> theta_deg;
  EXPECT_EQ(accepted, "yes");
  EXPECT_NEAR(x, kTruth.x, 0.01);
  EXPECT_NEAR(y, kTruth.y, 0.01);
  EXPECT_NEAR(theta_deg, RadToDeg(kTruth.theta), 0.5);
  EXPECT_EQ(lines[2].rfind(wall, 0), 0u);
  EXPECT_NE(lines[2].find(" no "), std::string::npos) << lines[2];
  // Columns line up: "accepted" starts at the same offset in every line.
  EXPECT_EQ(lines[0].find("accepted"), lines[1].find("yes"));
  EXPECT_EQ(lines[0].find("accepted"), lines[2].find("no "));
}

TEST_F(PalletctlLocalizeTest, UsageAndFlagErrors) {
  Outcome run = Palletctl("localize --help");
  EXPECT_EQ(run.exit_status, 0);
  EXPECT_NE(run.out.find("usage: palletctl localize"), std::string::npos);

  const std::string pallet = PalletRequest("pallet.json");
  // No server listens on port 1: a failure that is not bad input (exit 1),
  // and the message says the server could not be reached.
  run = Palletctl("localize --server 127.0.0.1:1 '" + pallet + "'");
  EXPECT_EQ(run.exit_status, 1);
  EXPECT_NE(run.err.find("UNAVAILABLE"), std::string::npos) << run.err;

  run = Palletctl("localize '" + pallet + "'");
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_NE(run.err.find("--local"), std::string::npos) << run.err;

  run = Palletctl("localize --local");
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_NE(run.err.find("no request files"), std::string::npos) << run.err;

  run = Palletctl("localize --local --seed abc '" + pallet + "'");
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_NE(run.err.find("--seed"), std::string::npos) << run.err;

  run = Palletctl("localize --local --range-sigma -1 '" + pallet + "'");
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_NE(run.err.find("--range-sigma"), std::string::npos) << run.err;

  run = Palletctl("localize --local --monte-carlo 1 '" + pallet + "'");
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_NE(run.err.find("--monte-carlo"), std::string::npos) << run.err;

  run = Palletctl("localize --local --verbose '" + pallet + "'");
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_NE(run.err.find("--verbose"), std::string::npos) << run.err;
  EXPECT_TRUE(run.out.empty());
}

TEST_F(PalletctlLocalizeTest, SameSeedSameAnswer) {
  const std::string pallet = PalletRequest("pallet.json");
  const Outcome a = Palletctl("localize --local --json --seed 3 '" + pallet + "'");
  const Outcome b = Palletctl("localize --local --json --seed 3 '" + pallet + "'");
  ASSERT_EQ(a.exit_status, 0) << a.err;
  v1::LocalizeResult ra, rb;
  ASSERT_TRUE(JsonToMessage(a.out, &ra).ok());
  ASSERT_TRUE(JsonToMessage(b.out, &rb).ok());
  EXPECT_EQ(ra.pose().x(), rb.pose().x());
  EXPECT_EQ(ra.pose().y(), rb.pose().y());
  EXPECT_EQ(ra.pose().theta(), rb.pose().theta());
}

}  // namespace
}  // namespace palletdock
