// The nuisance deviation of a real pallet from its drawing, the front-row
// candidate poses, and how the ray-cast test treats a worn pallet: against
// scenes whose true geometry and pose are known.
#include "core/localize/deviation_estimator.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "core/localize/acceptance_check.h"
#include "core/localize/front_row_hypotheses.h"
#include "core/model/builtin_models.h"
#include "core/scan/scan_averaging.h"
#include "core/scan/scan_points.h"
#include "core/sim/lidar_simulator.h"
#include "core/sim/scanner.h"

namespace palletdock {
namespace {

// Scans of `scene` from an S3000 with its noise, 4 of them as a standing truck takes.
AveragedScan ScanOf(const Scene& scene, std::uint64_t seed) {
  return *AverageScans(*SimulateScans(scene, SickS3000(), 4, seed));
}

Scene OnePallet(const PalletModel& model, const Pose2d& pose) {
  Scene scene;
  scene.pallets.push_back({model, pose});
  return scene;
}

const PalletModel& Euro() {
  static const PalletModel euro = *BuiltinModel("euro");
  return euro;
}

TEST(DeviationEstimatorTest, FindsTheRowsAndSpacingOfAPalletOffItsDrawing) {
  const ModelDeviation truth{{0.0, 0.045, 0.085}, 0.04, 0.0, {}, {}};
  const PalletModel site = *WithDeviation(Euro(), truth);
  const Pose2d poses[] = {{1.5, 0.2, 0.2}, {2.4, -0.5, -0.4}, {1.0, 0.4, 0.5}};
  for (std::uint64_t k = 0; k < std::size(poses); ++k) {
    const AveragedScan scan = ScanOf(OnePallet(site, poses[k]), 10 + k);
    const ModelDeviation d =
        EstimateDeviation(Euro(), poses[k], ToPoints(scan, 0.01), 0.03, DeviationOptions{});
    ASSERT_EQ(d.row_offsets.size(), 3u);
    EXPECT_EQ(d.row_offsets[0], 0.0);
    EXPECT_NEAR(d.row_offsets[1], truth.row_offsets[1], 0.012) << "pose " << k;
    EXPECT_NEAR(d.row_offsets[2], truth.row_offsets[2], 0.012) << "pose " << k;
    // At 2.4 m a centimetre across the face is two beams: the scale is
    // resolved to about 2 %.
    EXPECT_NEAR(d.width_scale, truth.width_scale, 0.02) << "pose " << k;
  }
}

// Far off, the rear row is reached by a beam or two: it stands as the middle
// row's share of depth says, as a real pallet's rows do.
TEST(DeviationEstimatorTest, ARowTooFewPointsPlaceFollowsTheSpacingOfTheRowsPlaced) {
  const ModelDeviation truth{{0.0, 0.04, 0.08}, 0.0, 0.0, {}, {}};
  const PalletModel site = *WithDeviation(Euro(), truth);
  const std::vector<BlockRow> rows = BlockRows(Euro());
  const double rear_front_x = rows[2].x - 0.5 * Euro().blocks()[rows[2].blocks[0]].depth;
  const Pose2d poses[] = {{1.5, 0.2, 0.2}, {2.0, -0.3, -0.3}, {1.2, 0.4, 0.4}};
  for (std::uint64_t k = 0; k < std::size(poses); ++k) {
    const std::vector<ScanPoint> all = ToPoints(ScanOf(OnePallet(site, poses[k]), 40 + k), 0.01);
    // The rear row's returns but one, as from far off.
    std::vector<ScanPoint> points;
    int rear_kept = 0;
    for (const ScanPoint& p : all) {
      const bool rear = poses[k].InverseTransform(p.position).x() > rear_front_x - 0.01;
      if (rear && rear_kept++ >= 1) continue;
      points.push_back(p);
    }
    ASSERT_LT(points.size(), all.size()) << "pose " << k;
    const ModelDeviation d = EstimateDeviation(Euro(), poses[k], points, 0.03, DeviationOptions{});
    EXPECT_NEAR(d.row_offsets[1], 0.04, 0.012) << "pose " << k;
    EXPECT_NEAR(d.row_offsets[2], 0.08, 0.024) << "pose " << k;
  }
}

TEST(DeviationEstimatorTest, ANominalPalletStaysNominalAndOffsetsStayInTheirBounds) {
  const Pose2d pose{1.8, 0.1, 0.3};
  const AveragedScan nominal = ScanOf(OnePallet(Euro(), pose), 3);
  const ModelDeviation d =
      EstimateDeviation(Euro(), pose, ToPoints(nominal, 0.01), 0.03, DeviationOptions{});
  EXPECT_NEAR(d.row_offsets[1], 0.0, 0.01);
  EXPECT_NEAR(d.row_offsets[2], 0.0, 0.01);
  EXPECT_NEAR(d.width_scale, 0.0, 0.01);

  // Rear row 25 cm deeper: farther than any real pallet, beyond the bound.
  const PalletModel far =
      *WithDeviation(Euro(), ModelDeviation{{0.0, 0.0, 0.25}, 0.0, 0.0, {}, {}});
  const DeviationOptions options;
  const ModelDeviation bounded = EstimateDeviation(
      Euro(), pose, ToPoints(ScanOf(OnePallet(far, pose), 4), 0.01), 0.03, options);
  EXPECT_LE(std::abs(bounded.row_offsets[2]), options.max_row_fraction * 1.055 + 1e-9);

  DeviationOptions off;
  off.enabled = false;
  const ModelDeviation none =
      EstimateDeviation(Euro(), pose, ToPoints(ScanOf(OnePallet(far, pose), 4), 0.01), 0.03, off);
  EXPECT_EQ(none.row_offsets, std::vector<double>(3, 0.0));
}

// Single blocks behind the front row off their row (hand-nailed pallets):
// each is found where it stands, within its bound, and a block of the
// front row never moves (the pose is defined by it).
TEST(DeviationEstimatorTest, FindsSingleBlocksOffTheirRow) {
  ModelDeviation truth{
      {0.0, 0.04, 0.07}, 0.0, 0.0, std::vector<double>(9, 0.0), std::vector<double>(9, 0.0)};
  truth.block_dx[4] = 0.015;  // middle row, centre block: deeper
  truth.block_dy[6] = 0.015;  // rear row, outer block: seen only on its front face
  const StatusOr<PalletModel> moved = WithDeviation(Euro(), truth);
  ASSERT_TRUE(moved.ok()) << moved.status().message();
  const PalletModel& site = *moved;
  const Pose2d pose{1.6, 0.1, 0.25};
  const AveragedScan scan = ScanOf(OnePallet(site, pose), 21);
  const DeviationOptions options;
  const ModelDeviation d = EstimateDeviation(Euro(), pose, ToPoints(scan, 0.01), 0.03, options);
  ASSERT_EQ(d.block_dx.size(), 9u);
  ASSERT_EQ(d.block_dy.size(), 9u);
  // The row offset takes the row's median: the moved block is found relative to it.
  EXPECT_NEAR(d.row_offsets[1] + d.block_dx[4], 0.04 + 0.015, 0.01);
  for (int b = 0; b < 9; ++b) {
    EXPECT_LE(std::abs(d.block_dx[b]), options.max_block_offset + 1e-9) << "block " << b;
    EXPECT_LE(std::abs(d.block_dy[b]), options.max_block_offset + 1e-9) << "block " << b;
  }
  const std::vector<BlockRow> rows = BlockRows(Euro());
  for (const int b : rows.front().blocks) {
    EXPECT_EQ(d.block_dx[b], 0.0);
    EXPECT_EQ(d.block_dy[b], 0.0);
  }
  // With the offsets off, none are reported.
  DeviationOptions off = options;
  off.max_block_offset = 0.0;
  EXPECT_TRUE(EstimateDeviation(Euro(), pose, ToPoints(scan, 0.01), 0.03, off).block_dx.empty());
}

TEST(FrontRowHypothesesTest, ProposeThePalletBesideAWall) {
  const Pose2d truth{2.0, -0.3, 0.25};
  Scene scene = OnePallet(Euro(), truth);
  // A wall along the side and one behind, broken into pieces.
  for (int k = 0; k < 8; ++k) scene.walls.push_back({{0.5 + 0.4 * k, 1.2}, {0.8 + 0.4 * k, 1.2}});
  const AveragedScan scan = ScanOf(scene, 7);
  const std::vector<Pose2d> hypotheses =
      FrontRowHypotheses(Euro(), ToPoints(scan, 0.01), scan.geometry.angle_increment, 0.06, 8);
  ASSERT_FALSE(hypotheses.empty());
  const Pose2d& best = hypotheses.front();
  EXPECT_NEAR(best.x, truth.x, 0.05);
  EXPECT_NEAR(best.y, truth.y, 0.05);
  EXPECT_NEAR(best.theta, truth.theta, 0.06);
}

TEST(AcceptanceTestOfWornPallets, AMissingRearBlockIsExcusedAMissingRowIsNot) {
  // Seen at an angle, so that the middle row shows through the fork openings.
  const Pose2d pose{1.5, -0.3, 0.45};
  std::vector<PalletBlock> blocks = Euro().blocks();
  const AcceptanceResult whole =
      TestAcceptance(Euro(), pose, ScanOf(OnePallet(Euro(), pose), 1), AcceptanceOptions{});
  ASSERT_TRUE(whole.accepted) << whole.reason;
  // A block of the middle row (rows of three, front first) that the intact
  // pallet shows, taken away.
  const std::vector<int> seen = whole.BlocksMatched();
  const auto middle = std::find_if(seen.begin(), seen.end(), [](int b) { return b >= 3 && b < 6; });
  ASSERT_NE(middle, seen.end());
  std::vector<PalletBlock> one_missing = blocks;
  one_missing.erase(one_missing.begin() + *middle);
  const PalletModel broken = *PalletModel::Create("broken", true, one_missing);
  const AcceptanceResult excused =
      TestAcceptance(Euro(), pose, ScanOf(OnePallet(broken, pose), 1), AcceptanceOptions{});
  EXPECT_TRUE(excused.accepted) << excused.reason;
  EXPECT_EQ(excused.missing_blocks, std::vector<int>{*middle});

  // Only the front and middle rows: a crate front with legs, not a pallet.
  const std::vector<PalletBlock> two_rows(blocks.begin(), blocks.begin() + 6);
  const PalletModel short_one = *PalletModel::Create("two rows", false, two_rows);
  const AcceptanceResult rejected =
      TestAcceptance(Euro(), pose, ScanOf(OnePallet(short_one, pose), 2), AcceptanceOptions{});
  EXPECT_FALSE(rejected.accepted);
  EXPECT_NE(rejected.reason.find("row 2"), std::string::npos) << rejected.reason;
}

}  // namespace
}  // namespace palletdock
