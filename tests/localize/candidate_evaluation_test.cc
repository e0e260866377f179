#include "core/localize/candidate_evaluation.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/geometry/angle.h"
#include "core/model/builtin_models.h"
#include "core/scan/scan_averaging.h"
#include "core/scan/scan_points.h"
#include "tests/localize/scene_fixture.h"

namespace palletdock {
namespace {

// Simulated clean scenes: the answers are the scenes' true poses.
class CandidateEvaluationTest : public ::testing::Test {
 protected:
  void Load(std::uint64_t seed) {
    scene_ = *GenerateScene(SceneKind::kClean, seed, scene_options_);
    scan_ = *AverageScans(SimulatedRequest(scene_, scene_options_, seed).scans);
    points_ = ToPoints(scan_, options_.range_sigma);
  }
  SceneGeneratorOptions scene_options_;
  LocalizerOptions options_;
  GeneratedScene scene_;
  AveragedScan scan_;
  std::vector<ScanPoint> points_;
  PalletModel euro_ = *BuiltinModel("euro");
};

TEST_F(CandidateEvaluationTest, AStartNearTheTruePoseIsFittedOntoItAndPasses) {
  int passed = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    Load(seed);
    const CandidateEvaluator evaluator(euro_, options_, scan_, points_);
    // 1 cm and 0.5 deg off, as a local minimisation leaves a right candidate.
    const Pose2d start = Compose(*scene_.target, Pose2d{0.01, -0.01, DegToRad(0.5)});
    const CandidateEvaluation c = evaluator.Evaluate(start);
    if (c.outcome != CandidateOutcome::kPassed) continue;
    ++passed;
    EXPECT_TRUE(c.acceptance.accepted);
    EXPECT_GT(c.fit.points_fitted, 0);
    EXPECT_NEAR(c.pose.x, scene_.target->x, 0.005) << "seed " << seed;
    EXPECT_NEAR(c.pose.y, scene_.target->y, 0.005) << "seed " << seed;
    // Clean scenes' RMS heading error is 0.13 deg: 0.6 deg is over 4 sigma.
    EXPECT_NEAR(AngleDifference(c.pose.theta, scene_.target->theta), 0.0, DegToRad(0.6));
  }
  EXPECT_GE(passed, 19);
}

TEST_F(CandidateEvaluationTest, AStartBesideThePalletIsNotWorthAFit) {
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    Load(seed);
    const CandidateEvaluator evaluator(euro_, options_, scan_, points_);
    // Half a pallet along its front face: most simulated returns miss the blocks.
    const Pose2d start = Compose(*scene_.target, Pose2d{0.0, 0.45, 0.0});
    const CandidateEvaluation c = evaluator.Evaluate(start);
    EXPECT_EQ(c.outcome, CandidateOutcome::kFarFromAcceptance) << "seed " << seed;
    EXPECT_FALSE(c.acceptance.accepted);
    EXPECT_EQ(c.fit.points_fitted, 0);
    EXPECT_NE(c.acceptance.code, RejectionCode::kNone);
  }
}

TEST_F(CandidateEvaluationTest, APoseTurnedAcrossThePalletDoesNotPass) {
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    Load(seed);
    const CandidateEvaluator evaluator(euro_, options_, scan_, points_);
    // A quarter turn about the front face's centre: the model's blocks
    // stand where the scan shows openings and empty floor.
    const Pose2d start = Compose(*scene_.target, Pose2d{0.0, 0.0, DegToRad(90.0)});
    EXPECT_NE(evaluator.Evaluate(start).outcome, CandidateOutcome::kPassed) << "seed " << seed;
  }
}

TEST(CandidateOptionsTest, EachBoundIsNamed) {
  std::string error;
  CandidateOptions options;
  EXPECT_TRUE(options.IsValid(&error)) << error;
  options.near_miss_ratio = 1.5;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("candidates.near_miss_ratio"), std::string::npos) << error;
  options = CandidateOptions{};
  options.max_pallets = 0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("candidates.max_pallets"), std::string::npos) << error;
}

}  // namespace
}  // namespace palletdock
