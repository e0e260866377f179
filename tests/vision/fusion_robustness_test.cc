// The colour filter under changed light, and on clean scenes where it must
// cost nothing: the same seeded scenes as LIDAR alone.
#include <gtest/gtest.h>

#include "tests/vision/fusion_fixture.h"

namespace palletdock {
namespace {

// Half the scenes at half, half at one and a half times the brightness, each
// also under a warm or a cold light (colour temperature +-1, see Lighting);
// the colour model was learned under the nominal light.
Lighting Changed(std::uint64_t seed) {
  Lighting light;
  light.brightness = (seed % 2 == 0) ? 0.5 : 1.5;
  light.colour_temperature = (seed / 2 % 2 == 0) ? 1.0 : -1.0;
  return light;
}

// Each case on its own: the bar must hold for adjacent pallets and for boxes
// beside alike, not only on their mix.
TEST(FusionRobustnessTest, AdjacentPalletsUnderChangedLight) {
  const FusionStats a = RunFusion(SceneKind::kAdjacent, 300, 500000, Changed, false);
  EXPECT_GE(a.VisionRate(), 0.97);
}

TEST(FusionRobustnessTest, BoxesBesideUnderChangedLight) {
  const FusionStats b = RunFusion(SceneKind::kBoxes, 300, 200000, Changed, false);
  EXPECT_GE(b.VisionRate(), 0.97);
}

TEST(FusionRobustnessTest, NoLossOnCleanScenes) {
  const FusionStats s =
      RunFusion(SceneKind::kClean, 200, 100000, [](std::uint64_t) { return Lighting(); });
  EXPECT_GE(s.vision_correct, s.lidar_correct);
  EXPECT_GE(s.VisionRate(), 0.99);
}

}  // namespace
}  // namespace palletdock
