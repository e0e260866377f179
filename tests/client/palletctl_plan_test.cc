// Runs the built palletctl plan and simulate-dock as a user does and checks
// the answers against an integration of the printed path done here, by a
// different method (fine midpoint steps) than the planner's own quadrature.
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "palletdock/v1/planning.pb.h"
#include "tests/client/palletctl_runner.h"

namespace palletdock {
namespace {

struct End {
  double x = 0.0, y = 0.0, theta = 0.0, kappa = 0.0;
};

// Integrates x' = cos(theta), y' = sin(theta), theta' = kappa(s) with small
// midpoint steps over every segment of the path.
End Integrate(const palletdock::v1::Path& path) {
  End e{path.start().x(), path.start().y(), path.start().theta(), path.start().kappa()};
  for (const auto& segment : path.segments()) {
    const double a = segment.kappa(0), b = segment.kappa(1), c = segment.kappa(2),
                 d = segment.kappa(3);
    auto kappa = [&](double s) { return a + s * (b + s * (c + s * d)); };
    const int steps = 200000;
    const double h = segment.length() / steps;
    for (int i = 0; i < steps; ++i) {
      const double s = i * h;
      const double theta_mid = e.theta + 0.5 * h * kappa(s) + h * h / 8.0 * (b + 2 * c * s);
      e.x += h * std::cos(theta_mid);
      e.y += h * std::sin(theta_mid);
      e.theta += h * kappa(s + 0.5 * h);
    }
    e.kappa = kappa(segment.length());
  }
  return e;
}

class PalletctlPlanTest : public PalletctlTest {};

TEST_F(PalletctlPlanTest, Fig11PathEndsAtTheGoal) {
  const Outcome run =
      Palletctl("plan --local --start 0,0,0,0 --goal 4.41,0.98,0.85,0.1 --json");
  ASSERT_EQ(run.exit_status, 0) << run.err;
  palletdock::v1::Path path;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(run.out, &path).ok()) << run.out;
  ASSERT_GE(path.segments_size(), 1);
  const End end = Integrate(path);
  EXPECT_NEAR(end.x, 4.41, 1e-3);
  EXPECT_NEAR(end.y, 0.98, 1e-3);
  EXPECT_NEAR(std::remainder(end.theta - 0.85, 2 * M_PI), 0.0, 1e-3);
  EXPECT_NEAR(end.kappa, 0.1, 1e-3);
  ASSERT_GT(path.samples_size(), 2);
  EXPECT_NEAR(path.samples(0).x(), 0.0, 1e-12);
}

TEST_F(PalletctlPlanTest, TableForPeopleAndBadInputNamesTheFlag) {
  Outcome run = Palletctl("plan --local --goal 3,0.5,0.2,0");
  EXPECT_EQ(run.exit_status, 0) << run.err;
  EXPECT_NE(run.out.find("length"), std::string::npos);
  run = Palletctl("plan --local --goal 3,nan,0.2,0");
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_NE(run.err.find("--goal"), std::string::npos) << run.err;
  run = Palletctl("plan --local --goal 3,0.2,0");
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_NE(run.err.find("--goal"), std::string::npos) << run.err;
}

TEST_F(PalletctlPlanTest, UnreachableWithinLimitsIsReportedInfeasible) {
  // A goal beside the start, turned back, with a curvature limit that makes
  // it impossible: never a path that breaks the limits.
  const Outcome run =
      Palletctl("plan --local --goal 0.3,0.3,3.0,0 --max-curvature 0.2 --json");
  EXPECT_EQ(run.exit_status, 1) << run.out;
  EXPECT_FALSE(run.err.empty());
  EXPECT_EQ(run.out.find("segments"), std::string::npos);
}

TEST_F(PalletctlPlanTest, SimulateDockWritesPlotAndTrajectory) {
  const std::string png = (dir_ / "dock.png").string();
  const std::string csv = (dir_ / "dock.csv").string();
  const Outcome run = Palletctl("simulate-dock --local --pallet 4,0.5,0.2 --seed 3 --plot '" + png +
                                "' --trajectory '" + csv + "'");
  ASSERT_EQ(run.exit_status, 0) << run.err;
  EXPECT_NE(run.out.find("docked"), std::string::npos) << run.out;
  const std::string image = ReadAll(png);
  ASSERT_GT(image.size(), 8u);
  EXPECT_EQ(image.substr(1, 3), "PNG");
  const std::vector<std::string> rows = Lines(ReadAll(csv));
  EXPECT_GT(rows.size(), 10u);
}

TEST_F(PalletctlPlanTest, SimulateDockPointsServerUsersToTheDockCommand) {
  const Outcome run = Palletctl("simulate-dock --server 127.0.0.1:1 --pallet 4,0.5,0.2");
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_NE(run.err.find("palletctl dock --server HOST:PORT --simulate"), std::string::npos)
      << run.err;
  // Its help offers no server-side flags (TLS) it would not take.
  const Outcome help = Palletctl("simulate-dock --help");
  EXPECT_EQ(help.exit_status, 0);
  EXPECT_EQ(help.out.find("--tls-ca"), std::string::npos) << help.out;
}

}  // namespace
}  // namespace palletdock
