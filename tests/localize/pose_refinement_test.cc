// The pose fit on pallets whose blocks behind the front row stand off their
// marks, as the blocks of real pallets do: the scenes' true pose is known, so
// the fit's heading is judged against it.
#include "core/localize/pose_refinement.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/geometry/angle.h"
#include "core/model/builtin_models.h"
#include "core/scan/scan_averaging.h"
#include "core/sim/lidar_simulator.h"
#include "core/sim/scanner.h"

namespace palletdock {
namespace {

// `model` with each block behind its front row moved up to `offset` along
// and across, uniformly: a pallet nailed by hand.
PalletModel WithBlocksOffTheirMarks(const PalletModel& model, double offset, Rng& rng) {
  std::vector<PalletBlock> blocks = model.blocks();
  for (PalletBlock& b : blocks) {
    if (b.x - 0.5 * b.depth < model.min_x() + 1e-6) continue;
    b.x += rng.Uniform(-offset, offset);
    b.y += rng.Uniform(-offset, offset);
  }
  return *PalletModel::Create(model.name() + "-nailed", model.symmetric_half_turn(), blocks);
}

// RMS heading error (degrees) of single-scan fits of the nominal model to
// pallets with blocks up to 2 cm off their marks, started at the true pose.
double HeadingRmsDeg(const RefinementOptions& options, int scenes) {
  const PalletModel euro = *BuiltinModel("euro");
  const ScannerSpec scanner = *ScannerByName("s3000");
  double sum_sq = 0.0;
  int fitted = 0;
  for (int k = 0; k < scenes; ++k) {
    Rng rng(Rng::Derive(4242, k));
    const double range = rng.Uniform(1.0, 2.5);
    const double bearing = rng.Uniform(-0.5, 0.5);
    const Pose2d truth{range * std::cos(bearing), range * std::sin(bearing),
                       bearing + rng.Uniform(-DegToRad(35.0), DegToRad(35.0))};
    Scene scene;
    scene.pallets.push_back({WithBlocksOffTheirMarks(euro, 0.02, rng), truth});
    const std::vector<LaserScan> scans =
        *SimulateScans(scene, scanner, 1, Rng::Derive(4242, 1000 + k));
    const AveragedScan averaged = *AverageScans(scans);
    const std::vector<ScanPoint> points = ToPoints(averaged, scanner.range_sigma);
    const PoseRefinement refinement(euro, options, averaged.geometry);
    const PoseFit fit = refinement.Fit(points, truth);
    if (fit.points_fitted == 0) continue;
    ++fitted;
    const double e = RadToDeg(AngleDifference(fit.pose.theta, truth.theta));
    sum_sq += e * e;
  }
  EXPECT_GE(fitted, scenes * 9 / 10);
  return std::sqrt(sum_sq / fitted);
}

TEST(PoseRefinementTest, BlocksOffTheirMarksBehindTheFrontHardlyTurnTheHeading) {
  RefinementOptions held_to_drawing;
  held_to_drawing.block_position_sigma = 0.0;
  // The same scenes and noise both times: a paired comparison.
  const double with_placement = HeadingRmsDeg(RefinementOptions{}, 200);
  const double without = HeadingRmsDeg(held_to_drawing, 200);
  std::printf("heading RMS: %.3f deg with the blocks' placement uncertainty, %.3f deg without\n",
              with_placement, without);
  EXPECT_LT(with_placement, 0.95 * without);
}

}  // namespace
}  // namespace palletdock
