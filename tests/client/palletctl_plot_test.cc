// The docking pictures: simulate-dock --plot and dock --simulate --plot
// (against a real palletdockd), their legend and the bad input to --plot;
// and the last frictions of a new user: what bench's --duration takes, an
// intrinsics-only --calib.
#include <gtest/gtest.h>
#include <signal.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "client/palletctl/localize_plot.h"
#include "tests/client/palletctl_runner.h"
#include "tests/server/server_process.h"

namespace palletdock {
namespace {

// The docking goal's arrow colour (BGR) in client/palletctl/docking_plot.cc.
const cv::Vec3b kGoalGreen(0, 140, 0);

// Pixels of `colour` in rows [top, bottom) of `image`.
int CountColour(const cv::Mat& image, const cv::Vec3b& colour, int top, int bottom) {
  int n = 0;
  for (int y = top; y < bottom; ++y)
    for (int x = 0; x < image.cols; ++x) n += image.at<cv::Vec3b>(y, x) == colour;
  return n;
}

// The legend is the band under the title (docking_plot.cc: kTop = 110 px),
// the map below it: the green arrow must be in both.
void ExpectGoalInLegendAndMap(const std::string& png) {
  const cv::Mat image = cv::imread(png);
  ASSERT_FALSE(image.empty()) << png;
  EXPECT_EQ(image.cols, 1000);
  EXPECT_GT(CountColour(image, kGoalGreen, 30, 100), 20) << "no goal arrow in the legend";
  EXPECT_GT(CountColour(image, kGoalGreen, 110, 640), 20) << "no goal arrow on the map";
}

class PalletctlPlotTest : public PalletctlTest {
 protected:
  // localize --local --plot of simulate-scan's scene of `kind`, seed `seed`;
  // the picture, also kept in the build tree (PALLETDOCK_PLOT_ARTEFACTS).
  cv::Mat LocalizePlot(const std::string& kind, int seed, const std::string& name) {
    const std::string scenes = (dir_ / kind).string();
    const Outcome scene = Palletctl("simulate-scan --kind " + kind + " --seed " +
                                    std::to_string(seed) + " --out '" + scenes + "'");
    EXPECT_EQ(scene.exit_status, 0) << scene.err;
    const std::string png = std::string(PALLETDOCK_PLOT_ARTEFACTS) + "/" + name;
    const Outcome run =
        Palletctl("localize --local --plot '" + png + "' '" + scenes + "/scene-0001.json'");
    EXPECT_EQ(run.exit_status, 0) << run.err;
    return cv::imread(png);
  }
};

// The plot's layout (client/palletctl/localize_plot.cc): a header of 82 px,
// the 900 px plot, the legend band of 150 px with the ellipse's inset at its
// right end (140 px wide, 8 px from the edge).
constexpr int kHeader = 82, kPlot = 900, kInsetLeft = 900 - 140 - 8;
const cv::Vec3b kRejectedRed(30, 30, 210), kUnmatchedBlack(0, 0, 0), kEllipseOrange(0, 140, 255);

int CountIn(const cv::Mat& image, const cv::Rect& area, const cv::Vec3b& colour) {
  int n = 0;
  for (int y = area.y; y < area.y + area.height; ++y)
    for (int x = area.x; x < area.x + area.width; ++x) n += image.at<cv::Vec3b>(y, x) == colour;
  return n;
}

TEST(LocalizePlotText, AxisLabelsNeverNegativeZero) {
  EXPECT_EQ(palletctl::AxisLabel(-0.0), "0.00");
  EXPECT_EQ(palletctl::AxisLabel(-1e-17), "0.00");
  EXPECT_EQ(palletctl::AxisLabel(-0.25), "-0.25");
  EXPECT_EQ(palletctl::AxisLabel(1.5), "1.50");
}

TEST(LocalizePlotText, VerdictWrapsAtSpacesWithinTheWidth) {
  const std::string verdict =
      "REJECTED  best candidate match 0.31: 0 simulated points behind the front row matched "
      "(need 2): a row of blocks with nothing behind it is not a pallet, and more words to wrap";
  const std::vector<std::string> lines = palletctl::WrapText(verdict, 0.45, 400);
  ASSERT_GE(lines.size(), 3u);
  std::string joined;
  for (const std::string& line : lines) {
    int baseline = 0;
    EXPECT_LE(cv::getTextSize(line, cv::FONT_HERSHEY_SIMPLEX, 0.45, 1, &baseline).width, 400)
        << line;
    joined += (joined.empty() ? "" : " ") + line;
  }
  // Only the break points changed: the double space after REJECTED stays.
  EXPECT_EQ(joined, verdict);
}

// A scene of clutter and no pallet: rejected, the best candidate far from
// matching (a blocked pallet's candidate matches almost every point, so it
// shows few unmatched ones). Its verdict stays inside the picture, the rejected candidate (red) and its unmatched
// simulated points (black crosses) are told apart, and the inset says there
// is no covariance.
TEST_F(PalletctlPlotTest, RejectedSceneIsReadable) {
  const cv::Mat image = LocalizePlot("empty", 2, "localize-plot-rejected.png");
  ASSERT_FALSE(image.empty());
  ASSERT_EQ(image.cols, kPlot);
  ASSERT_EQ(image.rows, kHeader + kPlot + 150);
  // Nothing written in the last 10 px of the header: the verdict wrapped.
  EXPECT_EQ(CountIn(image, {kPlot - 10, 0, 10, kHeader}, cv::Vec3b(255, 255, 255)), 10 * kHeader);
  const cv::Rect plot(0, kHeader, kPlot, kPlot);
  EXPECT_GT(CountIn(image, plot, kRejectedRed), 50);
  EXPECT_GT(CountIn(image, plot, kUnmatchedBlack), 10);
  EXPECT_EQ(CountIn(image, {kInsetLeft, kHeader + kPlot, 140, 150}, kEllipseOrange), 0);
}

// An accepted scene's covariance is millimetres: the inset draws it large.
TEST_F(PalletctlPlotTest, AcceptedSceneEllipseIsReadableInItsInset) {
  const cv::Mat image = LocalizePlot("clean", 3, "localize-plot-accepted.png");
  ASSERT_FALSE(image.empty());
  EXPECT_GT(CountIn(image, {kInsetLeft, kHeader + kPlot, 140, 150}, kEllipseOrange), 100);
}

TEST_F(PalletctlPlotTest, SimulateDockPlotHasTheGoalInItsLegend) {
  const std::string png = (dir_ / "dock.png").string();
  const Outcome run = Palletctl("simulate-dock --local --pallet 3,0.4,0.15 --plot " + png);
  ASSERT_EQ(run.exit_status, 0) << run.err;
  ExpectGoalInLegendAndMap(png);
  EXPECT_NE(Palletctl("simulate-dock --help").out.find("(mm)"), std::string::npos);
}

TEST_F(PalletctlPlotTest, SimulateDockPlotBadInput) {
  Outcome run =
      Palletctl("simulate-dock --local --pallet 3,0.4,0.15 --plot " + (dir_ / "dock.jpg").string());
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_NE(run.err.find("--plot: '" + (dir_ / "dock.jpg").string() + "' does not end in .png"),
            std::string::npos)
      << run.err;
  run = Palletctl("simulate-dock --local --pallet 3,0.4,0.15 --plot");
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_NE(run.err.find("--plot"), std::string::npos) << run.err;
  // Exit 1 when a file cannot be written (simulate-dock --help).
  run = Palletctl("simulate-dock --local --pallet 3,0.4,0.15 --plot " +
                  (dir_ / "missing" / "dock.png").string());
  EXPECT_EQ(run.exit_status, 1);
  EXPECT_NE(run.err.find("dock.png: cannot write the plot"), std::string::npos) << run.err;
}

TEST_F(PalletctlPlotTest, DockPlotBadInputFailsBeforeDocking) {
  // No server behind this address: each refusal must come before any attempt to reach one.
  const std::string server = "--server 127.0.0.1:9";
  Outcome run = Palletctl("dock --simulate " + server + " --plot " + (dir_ / "d.gif").string());
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_NE(run.err.find("does not end in .png"), std::string::npos) << run.err;
  run = Palletctl("dock --simulate " + server + " --plot " + (dir_ / "no" / "d.png").string());
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_NE(run.err.find("--plot: cannot write"), std::string::npos) << run.err;
  const std::string log = Write("log.jsonl", "");
  run = Palletctl("dock " + server + " --replay " + log + " --plot " + (dir_ / "d.png").string());
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_NE(run.err.find("--plot: only with --simulate"), std::string::npos) << run.err;
  EXPECT_EQ(run.err.find("attempt"), std::string::npos) << run.err;
}

TEST_F(PalletctlPlotTest, DockSimulatePlotThroughAServer) {
  testing::ServerProcess server;
  std::string error;
  ASSERT_TRUE(server.Start({}, &error)) << error;
  const std::string png = (dir_ / "dock.png").string();
  const Outcome run = Palletctl("dock --simulate --server " + server.address() + " --plot " + png);
  ASSERT_EQ(run.exit_status, 0) << run.out << run.err;
  ExpectGoalInLegendAndMap(png);
  server.Stop(SIGTERM, 30.0);
}

TEST_F(PalletctlPlotTest, BenchSaysHowLongItRuns) {
  testing::ServerProcess server;
  std::string error;
  ASSERT_TRUE(server.Start({}, &error)) << error;
  Outcome run = Palletctl("bench --server " + server.address() +
                          " --concurrency 1 --duration 0.6 --rounds 1 --scenes 1");
  EXPECT_EQ(run.exit_status, 0) << run.err;
  EXPECT_NE(run.err.find("0.6 s against the server, and as long for each in-process baseline"),
            std::string::npos)
      << run.err;
  EXPECT_NE(run.err.find("(--no-baseline: 0.6 s)"), std::string::npos) << run.err;
  run = Palletctl("bench --server " + server.address() +
                  " --concurrency 1 --duration 0.3 --no-baseline --scenes 1");
  EXPECT_EQ(run.exit_status, 0) << run.err;
  EXPECT_EQ(run.err.find("baseline"), std::string::npos) << run.err;
  server.Stop(SIGTERM, 30.0);
}

TEST_F(PalletctlPlotTest, IntrinsicsOnlyCalibrationWarns) {
  const std::string out = (dir_ / "cam").string();
  ASSERT_EQ(Palletctl("simulate-scan --kind adjacent --seed 3 --count 1 --image --out " + out)
                .exit_status,
            0);
  const std::string scene = out + "/scene-0001.json", image = out + "/scene-0001.png";
  // The simulated camera's calibration has its extrinsics: no warning.
  Outcome run =
      Palletctl("localize --local --image " + image + " --calib " + out + "/calib.json " + scene);
  EXPECT_EQ(run.exit_status, 0) << run.err;
  EXPECT_EQ(run.err.find("warning"), std::string::npos) << run.err;
  // What calibrate intrinsics writes: no rotation, no translation.
  const std::string intrinsics = Write(
      "intrinsics.json",
      R"({"image_width":640,"image_height":480,"camera_matrix":[330,0,320,0,330,240,0,0,1],)"
      R"("dist_coeffs":[-0.12,0.02,0,0,0],"rotation":[1,0,0,0,1,0,0,0,1],"translation":[0,0,0],)"
      R"("reprojection_rms":0.2})");
  run = Palletctl("localize --local --image " + image + " --calib " + intrinsics + " " + scene);
  EXPECT_NE(run.err.find("warning: --calib " + intrinsics + " has no LIDAR-to-camera extrinsics"),
            std::string::npos)
      << run.err;
  EXPECT_NE(run.err.find("palletctl calibrate extrinsics"), std::string::npos) << run.err;
}

}  // namespace
}  // namespace palletdock
