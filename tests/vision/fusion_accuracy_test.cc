// The paper's colour filter measured on its ambiguous cases: the same
// seeded scenes localized from LIDAR alone and with the camera.
#include <gtest/gtest.h>

#include "tests/vision/fusion_fixture.h"

namespace palletdock {
namespace {

Lighting Nominal(std::uint64_t) { return Lighting(); }

// The paper's case A: >= 99 % with vision, and better than LIDAR alone (100 %
// against 99.7 % when this was written). The filter cannot split a
// neighbour standing in front of the target from it (one wood-coloured
// region in the camera's view); the localizer's search beside the window
// finds such neighbours and explains their points away.
TEST(FusionAccuracyTest, AdjacentPallets) {
  const FusionStats s = RunFusion(SceneKind::kAdjacent, 300, 500000, Nominal);
  EXPECT_GE(s.VisionRate(), 0.99);
  EXPECT_GT(s.vision_correct, s.lidar_correct);
}

// Among boxes the localizer's own rules (the whole front row, the pockets
// empty) find as many pallets from LIDAR alone (300 of 300) as with the
// camera. The filter alone stays at >= 99 %; the camera must not cost a
// pallet where the product uses it, through LocalizeWithVision, whose
// fallback is there for what the filter alone gets wrong: in seed 200005
// the filter removes 38 of the search region's 73 returns, the pallet's
// own among them, and the filtered search answers a pose a column over.
TEST(FusionAccuracyTest, BoxesBeside) {
  const FusionStats s = RunFusion(SceneKind::kBoxes, 300, 200000, Nominal, true, true);
  EXPECT_GE(s.VisionRate(), 0.99);
  EXPECT_GE(s.product_correct, s.lidar_correct);
}

}  // namespace
}  // namespace palletdock
