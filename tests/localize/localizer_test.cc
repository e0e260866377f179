#include "core/localize/localizer.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/model/builtin_models.h"
#include "tests/localize/scene_fixture.h"

namespace palletdock {
namespace {

class LocalizerTest : public ::testing::Test {
 protected:
  LocalizeRequest CleanRequest(std::uint64_t seed) {
    scene_ = *GenerateScene(SceneKind::kClean, seed, options_);
    return SimulatedRequest(scene_, options_, seed);
  }
  SceneGeneratorOptions options_;
  GeneratedScene scene_;
  PalletModel euro_ = *BuiltinModel("euro");
  Localizer localizer_{LocalizerOptions{}};
};

TEST_F(LocalizerTest, FindsThePalletOfACleanScene) {
  const StatusOr<LocalizeResult> r = localizer_.Localize(CleanRequest(7), euro_);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_TRUE(r->accepted) << r->reason;
  const Pose2d& p = r->pallets[0].pose;
  EXPECT_NEAR(p.x, scene_.target->x, 0.01);
  EXPECT_NEAR(p.y, scene_.target->y, 0.01);
  EXPECT_NEAR(AngleDifference(p.theta, scene_.target->theta), 0.0, 0.01);
  EXPECT_GT(r->pallets[0].match_ratio, 0.8);
  EXPECT_GT(r->diagnostics.energy_evaluations, 0);
  EXPECT_TRUE(r->reason.empty());
}

TEST_F(LocalizerTest, SameSeedSameAnswer) {
  const LocalizeRequest request = CleanRequest(11);
  const auto a = localizer_.Localize(request, euro_);
  const auto b = localizer_.Localize(request, euro_);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->pallets.size(), b->pallets.size());
  ASSERT_FALSE(a->pallets.empty());
  EXPECT_EQ(a->pallets[0].pose.x, b->pallets[0].pose.x);
  EXPECT_EQ(a->pallets[0].pose.theta, b->pallets[0].pose.theta);
  EXPECT_EQ(a->diagnostics.energy_evaluations, b->diagnostics.energy_evaluations);
}

TEST_F(LocalizerTest, DetectionWithoutPriorReportsBothAdjacentPallets) {
  int both = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    GeneratedScene scene = *GenerateScene(SceneKind::kAdjacent, seed, options_);
    LocalizeRequest request = SimulatedRequest(scene, options_, seed);
    request.prior.reset();
    const auto r = localizer_.Localize(request, euro_);
    ASSERT_TRUE(r.ok());
    int found = 0;
    for (const Pose2d& truth : scene.pallets) {
      for (const LocalizedPallet& p : r->pallets) {
        if (std::hypot(p.pose.x - truth.x, p.pose.y - truth.y) < 0.03) ++found;
      }
    }
    both += found == 2;
  }
  EXPECT_GE(both, 7);
}

TEST_F(LocalizerTest, EmptySceneIsNotAcceptedAndSaysWhy) {
  const GeneratedScene scene = *GenerateScene(SceneKind::kEmpty, 3, options_);
  const auto r = localizer_.Localize(SimulatedRequest(scene, options_, 3), euro_);
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r->accepted);
  EXPECT_FALSE(r->reason.empty());
}

TEST_F(LocalizerTest, ScanWithNoReturnsIsAnsweredNotAnError) {
  LocalizeRequest request = CleanRequest(5);
  for (LaserScan& s : request.scans) s.ranges.assign(s.ranges.size(), NAN);
  const auto r = localizer_.Localize(request, euro_);
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r->accepted);
  EXPECT_NE(r->reason.find("points"), std::string::npos);
}

void ExpectInvalid(const Localizer& localizer, const PalletModel& model,
                   const LocalizeRequest& request, const std::string& field) {
  const auto r = localizer.Localize(request, model);
  ASSERT_FALSE(r.ok()) << "expected an error naming " << field;
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find(field), std::string::npos) << r.status().message();
}

TEST_F(LocalizerTest, BadInputNamesTheField) {
  const LocalizeRequest good = CleanRequest(2);
  LocalizeRequest r = good;
  r.scans.clear();
  ExpectInvalid(localizer_, euro_, r, "scans");
  r = good;
  r.scans[1].ranges.pop_back();
  ExpectInvalid(localizer_, euro_, r, "scans[1].ranges");
  r = good;
  r.scans[0].angle_increment = -0.1;
  ExpectInvalid(localizer_, euro_, r, "scans[0].angle_increment");
  r = good;
  r.prior->x = NAN;
  ExpectInvalid(localizer_, euro_, r, "prior.x");
  r = good;
  r.prior->theta = INFINITY;
  ExpectInvalid(localizer_, euro_, r, "prior.theta");
  r = good;
  r.search.radius = -1.0;
  ExpectInvalid(localizer_, euro_, r, "search.radius");
  r = good;
  r.search.angle = 4.0;
  ExpectInvalid(localizer_, euro_, r, "search.angle");
}

TEST(LocalizerOptionsTest, InvalidOptionsAreNamed) {
  LocalizerOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error));
  o.range_sigma = 0.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("range_sigma"), std::string::npos);
  o = LocalizerOptions{};
  o.acceptance.min_match_ratio = 1.5;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("acceptance.min_match_ratio"), std::string::npos);
  o = LocalizerOptions{};
  o.genetic.population_size = 1;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("genetic.population_size"), std::string::npos);
}

}  // namespace
}  // namespace palletdock

namespace palletdock {
namespace {

// GUM Supplement 1 against the law of propagation: on clean scenes the two
// covariances describe the same spread (the Monte Carlo one has sampling
// error, and the analytic one is never smaller than the variance factor
// allows, so they agree within a factor, not exactly).
TEST(LocalizerUncertaintyTest, MonteCarloAgreesWithAnalyticCovariance) {
  SceneGeneratorOptions scenes;
  LocalizerOptions options;
  options.uncertainty.monte_carlo = true;
  options.uncertainty.monte_carlo_samples = 200;
  // The Monte Carlo propagation draws the measurement's inputs (ranges,
  // face ends' bearings, corners' wear), not the geometry's priors: it is
  // compared with the analytic covariance of the same inputs, the model
  // taken as exact.
  options.refinement.marginalize_deviations = false;
  const Localizer localizer(options);
  const PalletModel euro = *BuiltinModel("euro");
  for (std::uint64_t seed = 21; seed <= 25; ++seed) {
    const GeneratedScene scene = *GenerateScene(SceneKind::kClean, seed, scenes);
    const auto r = localizer.Localize(SimulatedRequest(scene, scenes, seed), euro);
    ASSERT_TRUE(r.ok() && r->accepted);
    const LocalizedPallet& p = r->pallets[0];
    ASSERT_TRUE(p.monte_carlo_covariance.has_value());
    for (int i = 0; i < 3; ++i) {
      const double ratio = (*p.monte_carlo_covariance)(i, i) / p.covariance(i, i);
      EXPECT_GT(ratio, 0.3) << "seed " << seed << " axis " << i;
      EXPECT_LT(ratio, 2.0) << "seed " << seed << " axis " << i;
    }
  }
}

}  // namespace
}  // namespace palletdock
