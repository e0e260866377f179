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

}  // namespace
}  // namespace palletdock
