#ifndef PALLETDOCK_TESTS_VISION_FUSION_FIXTURE_H_
#define PALLETDOCK_TESTS_VISION_FUSION_FIXTURE_H_

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <functional>

#include "core/common/random.h"
#include "core/geometry/angle.h"
#include "core/localize/localizer.h"
#include "core/model/builtin_models.h"
#include "core/sim/camera_renderer.h"
#include "core/sim/lidar_simulator.h"
#include "core/sim/scene_appearance.h"
#include "core/sim/scene_generator.h"
#include "core/vision/colour_model.h"
#include "core/vision/colour_point_filter.h"
#include "core/vision/vision_localization.h"

namespace palletdock {

// The truck's camera as the filter knows it: the simulated camera's true
// calibration off by what the extrinsic calibration leaves (about 0.1 deg and
// 3 mm, see extrinsic_calibration_test), with a covariance of that size.
inline CameraCalibration CalibratedCamera() {
  CameraCalibration c = SimulatedForkliftCamera();
  const Eigen::Matrix3d error =
      Eigen::AngleAxisd(DegToRad(0.1), Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  c.rotation = error * c.rotation;
  c.translation += Eigen::Vector3d(0.002, -0.002, 0.001);
  Eigen::Matrix<double, 6, 6> cov = Eigen::Matrix<double, 6, 6>::Zero();
  cov.diagonal() << 3e-6, 3e-6, 3e-6, 9e-6, 9e-6, 9e-6;
  c.extrinsic_covariance = cov;
  return c;
}

// The pallet colour learned from labelled renders of clean scenes (seeds
// apart from every measured scene) under the nominal light.
inline ColourModel LearnedWoodModel(const CameraRenderer& renderer) {
  std::vector<cv::Mat> images, masks;
  for (std::uint64_t seed = 990000; seed < 990008; ++seed) {
    const GeneratedScene scene = *GenerateScene(SceneKind::kClean, seed);
    const RenderedImage image =
        *renderer.Render(scene.scene, DrawAppearance(scene.scene, seed), Lighting(), seed);
    images.push_back(image.bgr);
    masks.push_back(image.labels == static_cast<int>(PixelLabel::kPallet));
  }
  return *LearnColourModel(images, masks, /*white_balance=*/true);
}

struct FusionStats {
  int scenes = 0;
  int lidar_correct = 0;
  int vision_correct = 0;
  // Through LocalizeWithVision, the product's path (the filter with its
  // fallback to LIDAR alone); -1 when not run.
  int product_correct = -1;
  long points_removed = 0;

  double LidarRate() const { return static_cast<double>(lidar_correct) / scenes; }
  double VisionRate() const { return static_cast<double>(vision_correct) / scenes; }
};

// Scenes of `kind` from `first_seed` on, each localized from the same scans
// without and with the colour filter (image under `lighting(seed)`);
// correct = accepted with the first pallet within 3 cm and 1.5 deg of the
// target, as in the localizer's accuracy test.
inline FusionStats RunFusion(SceneKind kind, int scenes, std::uint64_t first_seed,
                             const std::function<Lighting(std::uint64_t)>& lighting,
                             bool run_lidar_alone = true, bool run_product_path = false) {
  const CameraRenderer renderer = *CameraRenderer::Create(SimulatedForkliftCamera());
  const ColourModel colour = LearnedWoodModel(renderer);
  const CameraCalibration calibration = CalibratedCamera();
  const PalletModel euro = *BuiltinModel("euro");
  const SceneGeneratorOptions options;
  const Localizer localizer{LocalizerOptions{}};
  FusionStats stats;
  auto correct = [](const StatusOr<LocalizeResult>& r, const Pose2d& target) {
    if (!r.ok() || !r->accepted) return false;
    const Pose2d& p = r->pallets[0].pose;
    return std::hypot(p.x - target.x, p.y - target.y) <= 0.03 &&
           std::abs(AngleDifference(p.theta, target.theta)) <= DegToRad(1.5);
  };
  for (int k = 0; k < scenes; ++k) {
    const std::uint64_t seed = first_seed + k;
    const GeneratedScene scene = *GenerateScene(kind, seed, options);
    LocalizeRequest request;
    request.scans = *SimulateScans(scene.scene, options.scanner, 10, Rng::Derive(seed, 1));
    request.prior = scene.prior;
    request.search = scene.search;
    ++stats.scenes;
    if (run_lidar_alone && correct(localizer.Localize(request, euro), *scene.target))
      ++stats.lidar_correct;
    const RenderedImage image = *renderer.Render(scene.scene, DrawAppearance(scene.scene, seed),
                                                 lighting(seed), Rng::Derive(seed, 2));
    const std::shared_ptr<const ColourPointFilter> filter = *ColourPointFilter::Create(
        calibration, image.bgr, colour, ColourFilterOptions(), euro, scene.prior, scene.search);
    if (run_product_path) {
      stats.product_correct =
          std::max(stats.product_correct, 0) +
          correct(LocalizeWithVision(localizer, request, euro, filter), *scene.target);
    }
    request.point_filter = filter;
    const StatusOr<LocalizeResult> with_vision = localizer.Localize(request, euro);
    EXPECT_TRUE(with_vision.ok()) << with_vision.status().ToString();
    if (with_vision.ok()) stats.points_removed += with_vision->diagnostics.points_removed_by_filter;
    if (correct(with_vision, *scene.target)) {
      ++stats.vision_correct;
    } else if (with_vision.ok()) {
      // Each failure, to tell the filter's mistakes from the localizer's.
      const Pose2d& t = *scene.target;
      std::printf("  %s seed %llu failed with vision: truth (%.3f, %.3f, %.1f deg), ",
                  SceneKindName(kind), static_cast<unsigned long long>(seed), t.x, t.y,
                  RadToDeg(t.theta));
      if (with_vision->pallets.empty()) {
        std::printf("no pallet");
      } else {
        const Pose2d& p = with_vision->pallets[0].pose;
        std::printf("found (%.3f, %.3f, %.1f deg) %s", p.x, p.y, RadToDeg(p.theta),
                    with_vision->accepted ? "accepted" : "rejected");
      }
      std::printf(", %d points removed\n", with_vision->diagnostics.points_removed_by_filter);
    }
  }
  std::printf("%s: %d scenes", SceneKindName(kind), stats.scenes);
  if (run_lidar_alone)
    std::printf(", LIDAR alone %d correct (%.1f %%)", stats.lidar_correct,
                100.0 * stats.LidarRate());
  std::printf(", with vision %d correct (%.1f %%), %.1f points removed per scene",
              stats.vision_correct, 100.0 * stats.VisionRate(),
              static_cast<double>(stats.points_removed) / stats.scenes);
  if (run_product_path)
    std::printf(", through LocalizeWithVision %d correct", stats.product_correct);
  std::printf("\n");
  return stats;
}

}  // namespace palletdock

#endif  // PALLETDOCK_TESTS_VISION_FUSION_FIXTURE_H_
