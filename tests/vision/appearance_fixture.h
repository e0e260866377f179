#ifndef PALLETDOCK_TESTS_VISION_APPEARANCE_FIXTURE_H_
#define PALLETDOCK_TESTS_VISION_APPEARANCE_FIXTURE_H_

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "core/vision/colour_calibration.h"
#include "core/vision/vision_localization.h"
#include "tests/vision/fusion_fixture.h"

namespace palletdock {

// The scenes per kind of the appearance tests: small enough for CI; set
// PALLETDOCK_APPEARANCE_SCENES for the larger runs the issue notes quote.
inline int AppearanceScenes(int fallback) {
  if (const char* n = std::getenv("PALLETDOCK_APPEARANCE_SCENES")) return std::max(1, std::atoi(n));
  return fallback;
}

// Every scene under its own light: brightness log-uniform in 30 % .. 200 %,
// colour temperature uniform in [-1, 1] (about 9000 K .. 3500 K).
inline Lighting SiteLight(std::uint64_t seed) {
  Rng rng(Rng::Derive(seed, 11));
  Lighting light;
  light.brightness = std::exp(rng.Uniform(std::log(0.3), std::log(2.0)));
  light.colour_temperature = rng.Uniform(-1.0, 1.0);
  return light;
}

// Boxes scenes get wood-coloured (kraft) boxes often, so that cardboard
// beside the pallet is tested, not a rare draw.
inline AppearanceOptions LookOptions(PalletLook look, SceneKind kind) {
  AppearanceOptions options;
  options.pallet_look = look;
  if (kind == SceneKind::kBoxes) options.wood_like_probability = 0.35;
  return options;
}

struct AppearanceScene {
  GeneratedScene scene;
  LocalizeRequest request;
  RenderedImage image;
};

inline AppearanceScene MakeAppearanceScene(const CameraRenderer& renderer, PalletLook look,
                                           SceneKind kind, std::uint64_t seed) {
  const SceneGeneratorOptions options;
  AppearanceScene s;
  s.scene = *GenerateScene(kind, seed, options);
  s.request.scans = *SimulateScans(s.scene.scene, options.scanner, 10, Rng::Derive(seed, 1));
  s.request.prior = s.scene.prior;
  s.request.search = s.scene.search;
  s.image =
      *renderer.Render(s.scene.scene, DrawAppearance(s.scene.scene, seed, LookOptions(look, kind)),
                       SiteLight(seed), Rng::Derive(seed, 2));
  return s;
}

// Correct as the localizer's accuracy test counts it: accepted with the
// first pallet within 3 cm and 1.5 deg of the target; with no pallet in the
// scene, nothing accepted.
inline bool Correct(const StatusOr<LocalizeResult>& r, const std::optional<Pose2d>& target) {
  if (!r.ok()) return false;
  if (!target) return !r->accepted;
  if (!r->accepted) return false;
  const Pose2d& p = r->pallets[0].pose;
  return std::hypot(p.x - target->x, p.y - target->y) <= 0.03 &&
         std::abs(AngleDifference(p.theta, target->theta)) <= DegToRad(1.5);
}

struct LookStats {
  int scenes = 0, lidar_correct = 0, vision_correct = 0, fallbacks = 0;
  long points_removed = 0;  // by the filter, in the answers it applied to
  // With PALLETDOCK_APPEARANCE_RAW set: the filter without the fallback (the
  // localizer given request.point_filter), for comparison.
  int raw_correct = -1;
  double LidarRate() const { return static_cast<double>(lidar_correct) / scenes; }
  double VisionRate() const { return static_cast<double>(vision_correct) / scenes; }
};

// `scenes` scenes of `kind` in `look` from `first_seed`, each localized from
// the same scans with LIDAR alone and through LocalizeWithVision with
// `colour`; prints one line.
inline LookStats RunLook(PalletLook look, SceneKind kind, int scenes, std::uint64_t first_seed,
                         const ColourModel& colour) {
  const CameraRenderer renderer = *CameraRenderer::Create(SimulatedForkliftCamera());
  const CameraCalibration calibration = CalibratedCamera();
  const PalletModel euro = *BuiltinModel("euro");
  const Localizer localizer{LocalizerOptions{}};
  LookStats stats;
  for (int k = 0; k < scenes; ++k) {
    const std::uint64_t seed = first_seed + k;
    const AppearanceScene s = MakeAppearanceScene(renderer, look, kind, seed);
    ++stats.scenes;
    const bool lidar = Correct(localizer.Localize(s.request, euro), s.scene.target);
    stats.lidar_correct += lidar;
    const std::shared_ptr<const ColourPointFilter> filter =
        *ColourPointFilter::Create(calibration, s.image.bgr, colour, ColourFilterOptions(), euro,
                                   s.scene.prior, s.scene.search);
    const StatusOr<LocalizeResult> with = LocalizeWithVision(localizer, s.request, euro, filter);
    if (std::getenv("PALLETDOCK_APPEARANCE_RAW")) {
      LocalizeRequest raw = s.request;
      raw.point_filter = filter;
      stats.raw_correct =
          std::max(stats.raw_correct, 0) + Correct(localizer.Localize(raw, euro), s.scene.target);
    }
    EXPECT_TRUE(with.ok()) << with.status().ToString();
    const bool vision = Correct(with, s.scene.target);
    stats.vision_correct += vision;
    if (with.ok() && with->diagnostics.filter_use == FilterUse::kFallback) ++stats.fallbacks;
    if (with.ok()) stats.points_removed += with->diagnostics.points_removed_by_filter;
    if (lidar != vision && with.ok()) {
      std::printf("  %s %s seed %llu: LIDAR alone %s, with vision %s (%s, %d removed",
                  PalletLookName(look), SceneKindName(kind), static_cast<unsigned long long>(seed),
                  lidar ? "correct" : "wrong", vision ? "correct" : "wrong",
                  FilterUseName(with->diagnostics.filter_use),
                  with->diagnostics.points_removed_by_filter);
      if (s.scene.target)
        std::printf(", truth (%.3f, %.3f, %.1f deg)", s.scene.target->x, s.scene.target->y,
                    RadToDeg(s.scene.target->theta));
      if (!with->pallets.empty()) {
        const Pose2d& p = with->pallets[0].pose;
        std::printf(", found (%.3f, %.3f, %.1f deg), coloured share %.2f", p.x, p.y,
                    RadToDeg(p.theta), filter->PalletColouredShare(euro, p));
      }
      std::printf(")\n");
    }
  }
  std::printf(
      "%-14s %-9s %3d scenes: LIDAR alone %5.1f %%, with vision %5.1f %% (%d fallbacks, %.1f "
      "points removed per scene)\n",
      PalletLookName(look), SceneKindName(kind), stats.scenes, 100.0 * stats.LidarRate(),
      100.0 * stats.VisionRate(), stats.fallbacks,
      static_cast<double>(stats.points_removed) / stats.scenes);
  if (stats.raw_correct >= 0)
    std::printf("%-14s %-9s     the filter without the fallback: %5.1f %%\n", PalletLookName(look),
                SceneKindName(kind), 100.0 * stats.raw_correct / stats.scenes);
  return stats;
}

// What `palletctl calibrate colour` does, on `count` clean scenes of `look`
// (seeds apart from every measured scene) under the site's varied light.
inline ColourCalibrationSummary CalibrateOnCleanScenes(PalletLook look, int count) {
  const CameraRenderer renderer = *CameraRenderer::Create(SimulatedForkliftCamera());
  std::vector<ColourCalibrationSample> samples;
  for (int k = 0; k < count; ++k) {
    const std::uint64_t seed = 880000 + k;
    AppearanceScene s = MakeAppearanceScene(renderer, look, SceneKind::kClean, seed);
    samples.push_back({"clean-" + std::to_string(seed), s.request, s.image.bgr});
  }
  StatusOr<ColourCalibrationSummary> summary =
      CalibrateColour(Localizer(LocalizerOptions{}), CalibratedCamera(), *BuiltinModel("euro"),
                      samples, ColourCalibrationOptions());
  EXPECT_TRUE(summary.ok()) << summary.status().ToString();
  if (summary.ok()) return *summary;
  ColourCalibrationSummary fallback;
  fallback.model = DefaultPalletColourModel();
  return fallback;
}

}  // namespace palletdock

#endif  // PALLETDOCK_TESTS_VISION_APPEARANCE_FIXTURE_H_
