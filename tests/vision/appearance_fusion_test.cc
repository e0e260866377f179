// Vision on every pallet look the simulator renders (issue 14): with the
// shipped default model it never does worse than LIDAR alone (the
// fallback), and with a model learned by CalibrateColour on 12 clean scenes
// of the look it also meets the case A and case B bars. Every scene has its
// own light (30 % .. 200 %, warm to cold).
#include <gtest/gtest.h>

#include "tests/vision/appearance_fixture.h"

namespace palletdock {
namespace {

constexpr SceneKind kKinds[] = {SceneKind::kClean, SceneKind::kBoxes,    SceneKind::kPipes,
                                SceneKind::kWall,  SceneKind::kAdjacent, SceneKind::kFrontal,
                                SceneKind::kEmpty};

// Seeds per kind, apart from each other and from the calibration scenes.
std::uint64_t FirstSeed(SceneKind kind) { return 700000 + 1000 * static_cast<int>(kind); }

class AppearanceFusionTest : public testing::TestWithParam<PalletLook> {};

TEST_P(AppearanceFusionTest, DefaultModelIsNeverWorseThanLidarAlone) {
  const ColourModel colour = DefaultPalletColourModel();
  for (SceneKind kind : kKinds) {
    const LookStats s = RunLook(GetParam(), kind, AppearanceScenes(6), FirstSeed(kind), colour);
    EXPECT_GE(s.vision_correct, s.lidar_correct) << SceneKindName(kind);
  }
}

TEST_P(AppearanceFusionTest, CalibratedModelMeetsTheBars) {
  const ColourCalibrationSummary summary = CalibrateOnCleanScenes(GetParam(), 12);
  std::printf(
      "%s: learned from %d of 12 images, %ld pallet and %ld background pixels, %zu + %zu "
      "components\n",
      PalletLookName(GetParam()), summary.images_used, summary.pallet_pixels,
      summary.background_pixels, summary.model.pallet.size(), summary.model.background.size());
  EXPECT_GE(summary.images_used, 8);
  for (SceneKind kind : kKinds) {
    const int scenes =
        AppearanceScenes(kind == SceneKind::kAdjacent || kind == SceneKind::kBoxes ? 12 : 6);
    const LookStats s = RunLook(GetParam(), kind, scenes, FirstSeed(kind), summary.model);
    EXPECT_GE(s.vision_correct, s.lidar_correct) << SceneKindName(kind);
    if (kind == SceneKind::kAdjacent || kind == SceneKind::kBoxes) {
      EXPECT_GE(s.VisionRate(), 0.99) << SceneKindName(kind);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(EveryLook, AppearanceFusionTest, testing::ValuesIn(kAllPalletLooks),
                         [](const testing::TestParamInfo<PalletLook>& info) {
                           std::string name = PalletLookName(info.param);
                           for (char& c : name)
                             if (c == '-') c = '_';
                           return name;
                         });

}  // namespace
}  // namespace palletdock
