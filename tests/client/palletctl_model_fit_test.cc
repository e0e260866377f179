// palletctl model fit and localize --plot, run as a user would: exit status,
// the files written, and messages naming the bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "core/geometry/angle.h"
#include "core/geometry/ray_cast.h"
#include "core/model/builtin_models.h"
#include "core/model/model_deviation.h"
#include "palletdock/v1/localize.pb.h"
#include "palletdock/v1/model.pb.h"
#include "proto/convert/json_io.h"
#include "proto/convert/model_adapter.h"
#include "proto/convert/request_files.h"
#include "tests/client/palletctl_runner.h"

namespace palletdock {
namespace {

namespace fs = std::filesystem;

// A 190-degree, 0.25-degree scan of `segments`, noise free, ranges in whole
// centimetres as an S3000 reports them.
LaserScan CastScan(const std::vector<Segment2d>& segments) {
  return palletdock::CastScan(segments, DegToRad(-95.0), DegToRad(0.25), 761, 0.01);
}

// A site's pallets: EUR pallets whose rows behind the front face stand 4
// and 8 cm deeper and whose blocks across the face stand 4 % wider apart
// than the EPAL drawing, as on real scans.
PalletModel SitePallet() {
  return *WithDeviation(*BuiltinModel("euro"), ModelDeviation{{0.0, 0.04, 0.08}, 0.04, 0.0, {}, {}});
}

class PalletctlModelFitTest : public PalletctlTest {
 protected:
  std::string SiteRequest(const std::string& name, const Pose2d& pose, bool prior) {
    LocalizeRequest request;
    request.scans = {CastScan(SitePallet().SegmentsAt(pose))};
    if (prior) request.prior = Pose2d{pose.x + 0.1, pose.y - 0.1, pose.theta + 0.1};
    return Write(name, LocalizeRequestToJson(request, "euro"));
  }

  std::string WallRequest(const std::string& name) {
    LocalizeRequest request;
    request.scans = {CastScan({Segment2d{{2.8, -6.0}, {2.8, 6.0}, {-1.0, 0.0}}})};
    request.prior = Pose2d{2.8, 0.0, 0.0};
    return Write(name, LocalizeRequestToJson(request, "euro"));
  }

  std::string Quote(const std::string& s) { return "'" + s + "'"; }
};

const Pose2d kPoses[] = {{1.6, 0.1, 0.1}, {2.2, -0.4, -0.3}, {1.2, 0.5, 0.35}, {2.6, 0.3, 0.0},
                         {1.9, -0.2, 0.5}};

TEST_F(PalletctlModelFitTest, RecoversTheSitePalletsRowsAndSpacing) {
  std::string files;
  for (size_t k = 0; k < std::size(kPoses); ++k)
    files += " " + Quote(SiteRequest("scan" + std::to_string(k) + ".json", kPoses[k], k % 2));
  const std::string out = (dir_ / "site.json").string();
  const Outcome run = Palletctl("model fit --out " + Quote(out) + files);
  ASSERT_EQ(run.exit_status, 0) << run.err << run.out;
  EXPECT_NE(run.out.find("fitted from 5 requests"), std::string::npos) << run.out;

  const StatusOr<PalletModel> fitted = ResolveModel(out);
  ASSERT_TRUE(fitted.ok()) << fitted.status().ToString();
  EXPECT_EQ(fitted->name(), "euro-site");
  const PalletModel truth = SitePallet();
  ASSERT_EQ(fitted->blocks().size(), truth.blocks().size());
  for (size_t b = 0; b < truth.blocks().size(); ++b) {
    EXPECT_NEAR(fitted->blocks()[b].x, truth.blocks()[b].x, 0.01) << "block " << b;
    EXPECT_NEAR(fitted->blocks()[b].y, truth.blocks()[b].y, 0.01) << "block " << b;
  }

  // The fitted model localizes the site's pallet at its true pose.
  const std::string request = SiteRequest("check.json", {2.0, 0.2, -0.2}, true);
  const Outcome check = Palletctl("localize --local --json " + Quote(request));
  ASSERT_EQ(check.exit_status, 0) << check.err;
  v1::LocalizeResult result;
  ASSERT_TRUE(JsonToMessage(Lines(check.out).at(0), &result).ok()) << check.out;
  ASSERT_TRUE(result.accepted()) << check.out;
  EXPECT_NEAR(result.pose().x(), 2.0, 0.015);
  EXPECT_NEAR(result.pose().y(), 0.2, 0.015);
}

TEST_F(PalletctlModelFitTest, BadInputExitsTwoNamingWhatIsWrong) {
  const std::string good = SiteRequest("good.json", kPoses[0], true);
  Outcome run = Palletctl("model fit " + Quote(good));
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_NE(run.err.find("--out MODEL.json is required"), std::string::npos) << run.err;

  const std::string bad = Write("bad.json", R"({"scans": [], "model": "euro"})");
  run = Palletctl("model fit --out " + Quote((dir_ / "m.json").string()) + " " + Quote(bad));
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_NE(run.err.find(bad + ": scans"), std::string::npos) << run.err;

  run = Palletctl("model fit --out " + Quote((dir_ / "m.json").string()) + " --model nosuch " +
                  Quote(good));
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_NE(run.err.find("--model"), std::string::npos) << run.err;

  std::string walls;
  for (int k = 0; k < 3; ++k) walls += " " + Quote(WallRequest("wall" + std::to_string(k) + ".json"));
  run = Palletctl("model fit --out " + Quote((dir_ / "m.json").string()) + walls);
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_NE(run.err.find("only 0 of 3 requests had a pallet accepted"), std::string::npos)
      << run.err;
  EXPECT_FALSE(fs::exists(dir_ / "m.json"));
}

TEST_F(PalletctlModelFitTest, PlotDrawsTheVerdictOfEachRequest) {
  const std::string pallet = SiteRequest("pallet.json", kPoses[0], true);
  const std::string wall = WallRequest("wall.json");
  const fs::path plots = dir_ / "plots";
  const Outcome run =
      Palletctl("localize --local --plot-dir " + Quote(plots.string()) + " " + Quote(pallet) +
                " " + Quote(wall));
  ASSERT_EQ(run.exit_status, 0) << run.err;
  const cv::Mat accepted = cv::imread((plots / "pallet.png").string(), cv::IMREAD_COLOR);
  const cv::Mat rejected = cv::imread((plots / "wall.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(accepted.empty());
  ASSERT_FALSE(rejected.empty());
  EXPECT_EQ(accepted.cols, 900);
  EXPECT_GT(accepted.rows, 900);
  // The fitted model is drawn in the accepted colour, a rejection in red.
  auto pixels_of = [](const cv::Mat& image, const cv::Vec3b& colour) {
    cv::Mat mask;
    cv::inRange(image, colour, colour, mask);
    return cv::countNonZero(mask);
  };
  EXPECT_GT(pixels_of(accepted, {190, 110, 0}), 200);
  EXPECT_GT(pixels_of(rejected, {30, 30, 210}), 50);
  EXPECT_LT(pixels_of(rejected, {190, 110, 0}), 200);
}

TEST_F(PalletctlModelFitTest, PlotRefusesBadDestinations) {
  const std::string a = SiteRequest("a.json", kPoses[0], true);
  const std::string b = SiteRequest("b.json", kPoses[1], true);
  Outcome run = Palletctl("localize --local --plot " + Quote((dir_ / "x.png").string()) + " " +
                          Quote(a) + " " + Quote(b));
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_NE(run.err.find("--plot-dir"), std::string::npos) << run.err;
  const std::string file = Write("not_a_dir", "x");
  run = Palletctl("localize --local --plot-dir " + Quote(file) + " " + Quote(a));
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_NE(run.err.find("--plot-dir"), std::string::npos) << run.err;
  run = Palletctl("localize --local --plot /nonexistent-dir/x.png " + Quote(a));
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_NE(run.err.find("--plot: /nonexistent-dir/x.png: cannot be written"), std::string::npos)
      << run.err;
}

}  // namespace
}  // namespace palletdock
