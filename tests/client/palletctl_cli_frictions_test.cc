// What a new user meets at palletctl's edges: angles in degrees, units in the
// tables and help, unit-mistake warnings, --version, --server addresses and
// the errors when no server answers.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <string>

#include "core/geometry/angle.h"
#include "palletdock/v1/planning.pb.h"
#include "proto/convert/json_io.h"
#include "tests/client/palletctl_runner.h"

namespace palletdock {
namespace {

// A loopback port nothing listens on: bound to find it free, then closed.
int FreePort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  address.sin_port = 0;
  EXPECT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)), 0);
  socklen_t length = sizeof(address);
  getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length);
  close(fd);
  return ntohs(address.sin_port);
}

class PalletctlCliTest : public PalletctlTest {
 protected:
  v1::Path Plan(const std::string& args) {
    const Outcome run = Palletctl("plan --local --json " + args);
    EXPECT_EQ(run.exit_status, 0) << run.err;
    v1::Path path;
    EXPECT_TRUE(JsonToMessage(run.out, &path).ok()) << run.out;
    return path;
  }
};

TEST_F(PalletctlCliTest, DegreeSuffixIsTheSameAngleInRadians) {
  // The truth of deploy/examples/scene-clean.json: 82.2 deg is 1.4347 rad.
  const v1::Path degrees = Plan("--pallet 2.526,1.791,82.2deg");
  const v1::Path radians = Plan("--pallet 2.526,1.791," + std::to_string(DegToRad(82.2)));
  EXPECT_NEAR(degrees.goal().theta(), DegToRad(82.2), 1e-9);
  EXPECT_NEAR(degrees.goal().theta(), radians.goal().theta(), 1e-6);
  EXPECT_NEAR(degrees.goal().x(), radians.goal().x(), 1e-6);
  const v1::Path goal = Plan("--goal 4.41,0.98,48.7deg,0.1");
  EXPECT_NEAR(goal.goal().theta(), DegToRad(48.7), 1e-9);
}

TEST_F(PalletctlCliTest, ABareAngleAboveTwoPiWarnsOfDegrees) {
  Outcome run = Palletctl("plan --local --pallet 2.526,1.791,82.21");
  EXPECT_NE(run.err.find("warning: --pallet: angle 82.21 is more than 2 pi, taken as radians"),
            std::string::npos)
      << run.err;
  EXPECT_NE(run.err.find("write 82.21deg"), std::string::npos) << run.err;
  run = Palletctl("plan --local --pallet 2.526,1.791,1.4348");
  EXPECT_EQ(run.exit_status, 0) << run.err;
  EXPECT_EQ(run.err.find("warning"), std::string::npos) << run.err;
}

TEST_F(PalletctlCliTest, DegreeSuffixOnlyOnAngles) {
  Outcome run = Palletctl("plan --local --pallet 2.5deg,1.8,0.2");
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_NE(run.err.find("--pallet: '2.5deg': item 1 is not an angle"), std::string::npos)
      << run.err;
  run = Palletctl("plan --local --pallet 2.5,1.8,abcdeg");
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_NE(run.err.find("radians, or degrees as 82.2deg"), std::string::npos) << run.err;
}

TEST_F(PalletctlCliTest, PlanTableNamesItsColumnsAndUnits) {
  const Outcome run = Palletctl("plan --local --pallet 2.526,1.791,82.2deg");
  ASSERT_EQ(run.exit_status, 0) << run.err;
  for (const char* label :
       {"x [m]", "y [m]", "theta [rad]", "[deg]", "kappa [1/m]", "a [1/m]", "b [1/m^2]",
        "c [1/m^3]", "d [1/m^4]", "length [m]", "kappa(s) = a + b s + c s^2 + d s^3"})
    EXPECT_NE(run.out.find(label), std::string::npos) << label << "\n" << run.out;
  // The goal row shows the angle typed in degrees in both units.
  EXPECT_NE(run.out.find("1.4347    82.20"), std::string::npos) << run.out;
  const Outcome help = Palletctl("plan --help");
  EXPECT_NE(help.out.find("82.2deg"), std::string::npos);
  EXPECT_NE(help.out.find("m, m, rad, 1/m"), std::string::npos);
}

TEST_F(PalletctlCliTest, RangesInMillimetresWarn) {
  std::string ranges;
  for (int i = 0; i < 61; ++i) ranges += (i ? "," : "") + std::to_string(2300 + i);
  const std::string request =
      Write("mm.json", R"({"scans": [{"angle_min": -0.3, "angle_increment": 0.01,
                           "range_min": 0.05, "range_max": 30.0, "ranges": [)" +
                           ranges + R"(]}], "prior": {"x": 2.3, "y": 0, "theta": 0}})");
  const Outcome run = Palletctl("localize --local '" + request + "'");
  EXPECT_NE(run.err.find("warning: " + request +
                         ": scans[0].ranges: 61 of 61 ranges are beyond range_max (30 m)"),
            std::string::npos)
      << run.err;
  EXPECT_NE(run.err.find("would fit as millimetres"), std::string::npos) << run.err;
}

TEST_F(PalletctlCliTest, PriorInDegreesWarns) {
  std::string ranges;
  for (int i = 0; i < 61; ++i) ranges += (i ? "," : "") + std::string("2.3");
  const std::string request =
      Write("deg.json", R"({"scans": [{"angle_min": -0.3, "angle_increment": 0.01,
                            "range_min": 0.05, "range_max": 30.0, "ranges": [)" +
                            ranges + R"(]}], "prior": {"x": 2.3, "y": 0, "theta": 82.21}})");
  const Outcome run = Palletctl("localize --local '" + request + "'");
  EXPECT_NE(run.err.find("prior.theta: 82.21 is more than 2 pi"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("82.21 deg is 1.4348 rad"), std::string::npos) << run.err;
}

TEST_F(PalletctlCliTest, RangeSigmaIsCheckedLikeRangeNoise) {
  const std::string request = PALLETDOCK_SOURCE_DIR "/deploy/examples/scene-clean.json";
  for (const char* sigma : {"10", "1", "0", "-0.01"}) {
    const Outcome run =
        Palletctl(std::string("localize --local --range-sigma ") + sigma + " '" + request + "'");
    EXPECT_EQ(run.exit_status, 2) << sigma;
    EXPECT_NE(run.err.find("--range-sigma: must be in (0, 1) metres"), std::string::npos)
        << run.err;
  }
}

TEST_F(PalletctlCliTest, VersionOfBothPrograms) {
  const Outcome run = Palletctl("--version");
  EXPECT_EQ(run.exit_status, 0);
  EXPECT_EQ(run.out, std::string("palletctl ") + PALLETDOCK_VERSION + "\n");
  const int status = std::system((std::string("'") + PALLETDOCKD_PATH + "' --version > '" +
                                  (dir_ / "version.txt").string() + "'")
                                     .c_str());
  EXPECT_EQ(status, 0);
  EXPECT_EQ(ReadAll(dir_ / "version.txt"), std::string("palletdockd ") + PALLETDOCK_VERSION + "\n");
}

TEST_F(PalletctlCliTest, ServerAddressWithoutPortIsAnErrorNamingTheFlag) {
  for (const char* command : {"plan --pallet 2.5,1.8,0.2", "dock --simulate", "bench"}) {
    const Outcome run = Palletctl(std::string(command) + " --server 127.0.0.1");
    EXPECT_EQ(run.exit_status, 2) << command;
    EXPECT_NE(run.err.find("--server: '127.0.0.1' has no port (give HOST:PORT, e.g. "
                           "127.0.0.1:50051)"),
              std::string::npos)
        << command << ": " << run.err;
  }
  Outcome run = Palletctl("plan --pallet 2.5,1.8,0.2 --server 127.0.0.1:99999");
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_NE(run.err.find("port '99999' is not a number in [1, 65535]"), std::string::npos)
      << run.err;
  run = Palletctl("plan --pallet 2.5,1.8,0.2 --server ::1:50051");
  EXPECT_NE(run.err.find("brackets, [::1]:50051"), std::string::npos) << run.err;
}

TEST_F(PalletctlCliTest, NoServerIsAPlainConnectionError) {
  const std::string server = "127.0.0.1:" + std::to_string(FreePort());
  const std::string request = PALLETDOCK_SOURCE_DIR "/deploy/examples/scene-clean.json";
  for (const std::string& command : {"localize --server " + server + " '" + request + "'",
                                     "plan --server " + server + " --pallet 2.5,1.8,0.2"}) {
    const Outcome run = Palletctl(command);
    EXPECT_EQ(run.exit_status, 1) << command;
    EXPECT_NE(run.err.find("cannot reach palletdockd at " + server +
                           ": nothing answered there (is palletdockd running"),
              std::string::npos)
        << command << ": " << run.err;
  }
}

TEST_F(PalletctlCliTest, DockWithNoServerFailsFastCountingItsAttempts) {
  const std::string server = "127.0.0.1:" + std::to_string(FreePort());
  const auto start = std::chrono::steady_clock::now();
  const Outcome run = Palletctl("dock --simulate --server " + server);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(run.exit_status, 1);
  EXPECT_NE(run.err.find("no connection to " + server + " (attempt 1 of 3), retrying"),
            std::string::npos)
      << run.err;
  EXPECT_NE(run.err.find("cannot reach palletdockd at " + server + " (--server) after 3 attempts"),
            std::string::npos)
      << run.err;
  // Three 1 s attempts; before, the silence lasted 51 s.
  EXPECT_LT(seconds, 20.0);
}

}  // namespace
}  // namespace palletdock
