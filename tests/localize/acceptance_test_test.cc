#include "core/localize/acceptance_test.h"

#include <gtest/gtest.h>

#include <limits>

#include "core/model/builtin_models.h"
#include "core/scan/scan_averaging.h"
#include "tests/localize/scene_fixture.h"

namespace palletdock {
namespace {

TEST(AcceptanceTest, TruePoseAcceptedShiftedPoseRejected) {
  SceneGeneratorOptions options;
  const PalletModel euro = *BuiltinModel("euro");
  int accepted_true = 0, accepted_shifted = 0;
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    const GeneratedScene scene = *GenerateScene(SceneKind::kClean, seed, options);
    const LocalizeRequest request = SimulatedRequest(scene, options, seed);
    const AveragedScan scan = *AverageScans(request.scans);
    accepted_true += TestAcceptance(euro, *scene.target, scan, AcceptanceOptions{}).accepted;
    // 10 cm off along the front face: the simulated points fall beside the blocks.
    const Pose2d shifted = Compose(*scene.target, Pose2d{0.0, 0.10, 0.0});
    const AcceptanceResult r = TestAcceptance(euro, shifted, scan, AcceptanceOptions{});
    accepted_shifted += r.accepted;
    if (!r.accepted) {
      EXPECT_FALSE(r.reason.empty());
    }
  }
  EXPECT_GE(accepted_true, 29);
  EXPECT_EQ(accepted_shifted, 0);
}

TEST(AcceptanceTest, CentroidOffsetPointsFromTheModelToTheData) {
  SceneGeneratorOptions options;
  const PalletModel euro = *BuiltinModel("euro");
  const GeneratedScene scene = *GenerateScene(SceneKind::kClean, 4, options);
  const AveragedScan scan = *AverageScans(SimulatedRequest(scene, options, 4).scans);
  // Pose 2 cm too far along the line of sight: the offset pulls it back.
  const Eigen::Vector2d los = scene.target->Translation().normalized();
  Pose2d off = *scene.target;
  off.x += 0.02 * los.x();
  off.y += 0.02 * los.y();
  const AcceptanceResult r = TestAcceptance(euro, off, scan, AcceptanceOptions{});
  EXPECT_LT(r.centroid_offset.dot(los), -0.01);
}

// Beams a point filter removed are unknown evidence, except where their
// return lay beyond the model's face: then the beam went through where the
// pose puts a block, and that contradicts the pose whatever it met.
TEST(AcceptanceTest, FilteredReturnsBeyondTheModelStillContradictIt) {
  SceneGeneratorOptions options;
  const PalletModel euro = *BuiltinModel("euro");
  const GeneratedScene scene = *GenerateScene(SceneKind::kClean, 6, options);
  AveragedScan scan = *AverageScans(SimulatedRequest(scene, options, 6).scans);
  // Filter every return, as if vision had said none of them is the pallet.
  scan.filtered.assign(scan.ranges.size(), false);
  scan.removed_ranges.assign(scan.ranges.size(), std::numeric_limits<double>::quiet_NaN());
  for (size_t i = 0; i < scan.ranges.size(); ++i) {
    if (!scan.IsReturn(static_cast<int>(i))) continue;
    scan.filtered[i] = true;
    scan.removed_ranges[i] = scan.ranges[i];
    scan.ranges[i] = std::numeric_limits<double>::quiet_NaN();
    scan.return_count[i] = 0;
  }
  const Eigen::Vector2d los = scene.target->Translation().normalized();
  auto along_sight = [&](double metres) {
    Pose2d p = *scene.target;
    p.x += metres * los.x();
    p.y += metres * los.y();
    return p;
  };
  // 40 cm nearer than the pallet: the removed returns lie behind its faces.
  const AcceptanceResult nearer = TestAcceptance(euro, along_sight(-0.4), scan, {});
  EXPECT_FALSE(nearer.accepted);
  EXPECT_GT(nearer.see_through, 10);
  EXPECT_GE(nearer.see_through, nearer.simulated_points / 2);
  // 40 cm farther: the removed returns are mostly in front of it, no
  // evidence (only beams through the real pallet's openings reach beyond).
  const AcceptanceResult farther = TestAcceptance(euro, along_sight(0.4), scan, {});
  EXPECT_LT(farther.see_through, nearer.see_through / 4);
  EXPECT_LT(farther.simulated_points, nearer.simulated_points / 4);
}

// The scene's pallet rebuilt from the euro model's blocks after `change`,
// scanned at the scene's true pose: the truth is the scene's, the pallet is
// what a real one may be.
template <typename Change>
AveragedScan ScanOfChangedPallet(GeneratedScene scene, const SceneGeneratorOptions& options,
                                 std::uint64_t seed, Change change) {
  std::vector<PalletBlock> blocks = BuiltinModel("euro")->blocks();
  change(&blocks);
  scene.scene.pallets[0].model = *PalletModel::Create("changed", true, blocks);
  return *AverageScans(SimulatedRequest(scene, options, seed).scans);
}

// A pallet seen along its side shows no front to dock at: even its true pose
// is not accepted, and the reason says why.
TEST(AcceptanceTest, SideOnPalletsTruePoseShowsNoFront) {
  SceneGeneratorOptions options;
  const PalletModel euro = *BuiltinModel("euro");
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const GeneratedScene scene = *GenerateScene(SceneKind::kSideOn, seed, options);
    ASSERT_FALSE(scene.target.has_value());
    const AveragedScan scan = *AverageScans(SimulatedRequest(scene, options, seed).scans);
    const AcceptanceResult r = TestAcceptance(euro, scene.pallets[0], scan, {});
    EXPECT_FALSE(r.accepted) << "seed " << seed;
    EXPECT_NE(r.reason.find("front face"), std::string::npos) << r.reason;
  }
}

// A front block the beams reach but that is not there (two boxes and a gap
// look like that, a real pallet never does) rejects the true pose of the
// rest; with whole_front_row off the rest alone may pass.
TEST(AcceptanceTest, AFrontBlockMissingRejectsThePose) {
  SceneGeneratorOptions options;
  const PalletModel euro = *BuiltinModel("euro");
  int rejected_for_it = 0, accepted_without_the_rule = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const GeneratedScene scene = *GenerateScene(SceneKind::kClean, seed, options);
    const AveragedScan scan = ScanOfChangedPallet(scene, options, seed, [](auto* blocks) {
      // The euro model's first block is a front-row corner block.
      ASSERT_NEAR((*blocks)[0].x, 0.5 * (*blocks)[0].depth, 1e-9);
      blocks->erase(blocks->begin());
    });
    const AcceptanceResult r = TestAcceptance(euro, *scene.target, scan, {});
    EXPECT_FALSE(r.accepted) << "seed " << seed;
    rejected_for_it += r.reason.find("front row") != std::string::npos;
    AcceptanceOptions lenient;
    lenient.whole_front_row = false;
    accepted_without_the_rule += TestAcceptance(euro, *scene.target, scan, lenient).accepted;
  }
  // Seen from the other corner the missing block may be hidden by its
  // neighbour: then it is not "in view" and other rules decide.
  EXPECT_GE(rejected_for_it, 15);
  EXPECT_GT(accepted_without_the_rule, 0);
}

// Rows behind the front 4 cm deeper than drawn (and not estimated: the test
// alone, without the localizer's deviation estimate) stay within the gate
// that grows with depth; the paper's fixed 3 cm gate rejects most of them.
TEST(AcceptanceTest, RowsOffTheirDrawingPassTheGateThatGrowsWithDepth) {
  SceneGeneratorOptions options;
  const PalletModel euro = *BuiltinModel("euro");
  int accepted = 0, accepted_fixed_gate = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const GeneratedScene scene = *GenerateScene(SceneKind::kClean, seed, options);
    const AveragedScan scan = ScanOfChangedPallet(scene, options, seed, [](auto* blocks) {
      for (PalletBlock& b : *blocks)
        if (b.x > 0.2) b.x += 0.04;
    });
    accepted += TestAcceptance(euro, *scene.target, scan, {}).accepted;
    AcceptanceOptions fixed;
    fixed.match_distance_per_depth = 0.0;
    accepted_fixed_gate += TestAcceptance(euro, *scene.target, scan, fixed).accepted;
  }
  EXPECT_GE(accepted, 19);
  EXPECT_LE(accepted_fixed_gate, 10);
}

}  // namespace
}  // namespace palletdock
