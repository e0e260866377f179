// What the paper's colour fusion costs: the filter alone on a 640 x 480
// image, and a localization with and without it, on 32 seeded case-B scenes;
// the same with a learned mixture model (4 pallet and 8 background colours)
// on new-pine pallets and wood-coloured boxes under varied light, through
// LocalizeWithVision (which may search twice); and `calibrate colour` on 12
// images.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "core/common/random.h"
#include "core/localize/localizer.h"
#include "core/model/builtin_models.h"
#include "core/scan/scan_averaging.h"
#include "core/sim/camera_renderer.h"
#include "core/sim/lidar_simulator.h"
#include "core/sim/scene_appearance.h"
#include "core/sim/scene_generator.h"
#include "core/vision/colour_calibration.h"
#include "core/vision/colour_model.h"
#include "core/vision/colour_point_filter.h"
#include "core/vision/vision_localization.h"

namespace palletdock {
namespace {

constexpr int kScenes = 32;

struct Case {
  LocalizeRequest request;
  std::optional<Pose2d> prior;
  SearchWindow search;
  cv::Mat image;
  AveragedScan averaged;
};

struct Fixture {
  PalletModel euro = *BuiltinModel("euro");
  CameraCalibration calibration = SimulatedForkliftCamera();
  ColourModel colour;
  std::vector<Case> cases;

  Fixture() {
    const CameraRenderer renderer = *CameraRenderer::Create(calibration);
    std::vector<cv::Mat> images, masks;
    for (std::uint64_t seed = 990000; seed < 990004; ++seed) {
      const GeneratedScene scene = *GenerateScene(SceneKind::kClean, seed);
      const RenderedImage image =
          *renderer.Render(scene.scene, DrawAppearance(scene.scene, seed), Lighting(), seed);
      images.push_back(image.bgr);
      masks.push_back(image.labels == static_cast<int>(PixelLabel::kPallet));
    }
    colour = *LearnColourModel(images, masks, true);
    for (int k = 0; k < kScenes; ++k) {
      const std::uint64_t seed = 200000 + k;
      const GeneratedScene scene = *GenerateScene(SceneKind::kBoxes, seed);
      Case c;
      c.request.scans = *SimulateScans(scene.scene, SickS3000(), 10, Rng::Derive(seed, 1));
      c.request.prior = scene.prior;
      c.request.search = scene.search;
      c.image =
          renderer.Render(scene.scene, DrawAppearance(scene.scene, seed), Lighting(), seed)->bgr;
      c.averaged = *AverageScans(c.request.scans);
      cases.push_back(std::move(c));
    }
  }
};

const Fixture& Shared() {
  static const Fixture* fixture = new Fixture();
  return *fixture;
}

// Brightness log-uniform in 30 % .. 200 %, colour temperature in [-1, 1].
Lighting SiteLight(std::uint64_t seed) {
  Rng rng(Rng::Derive(seed, 11));
  Lighting light;
  light.brightness = std::exp(rng.Uniform(std::log(0.3), std::log(2.0)));
  light.colour_temperature = rng.Uniform(-1.0, 1.0);
  return light;
}

// New-pine pallets: 12 clean scenes to calibrate on, 32 case-B scenes with
// kraft boxes (35 %) to measure.
struct MixtureFixture {
  PalletModel euro = *BuiltinModel("euro");
  CameraCalibration calibration = SimulatedForkliftCamera();
  std::vector<ColourCalibrationSample> samples;
  ColourModel colour;
  std::vector<Case> cases;

  MixtureFixture() {
    const CameraRenderer renderer = *CameraRenderer::Create(calibration);
    AppearanceOptions look;
    look.pallet_look = PalletLook::kNewPine;
    for (std::uint64_t seed = 880000; seed < 880012; ++seed) {
      const GeneratedScene scene = *GenerateScene(SceneKind::kClean, seed);
      ColourCalibrationSample sample;
      sample.name = std::to_string(seed);
      sample.request.scans = *SimulateScans(scene.scene, SickS3000(), 10, Rng::Derive(seed, 1));
      sample.request.prior = scene.prior;
      sample.request.search = scene.search;
      sample.image = renderer
                         .Render(scene.scene, DrawAppearance(scene.scene, seed, look),
                                 SiteLight(seed), Rng::Derive(seed, 2))
                         ->bgr;
      samples.push_back(std::move(sample));
    }
    colour = CalibrateColour(Localizer(LocalizerOptions{}), calibration, euro, samples,
                             ColourCalibrationOptions())
                 ->model;
    look.wood_like_probability = 0.35;
    for (int k = 0; k < kScenes; ++k) {
      const std::uint64_t seed = 200000 + k;
      const GeneratedScene scene = *GenerateScene(SceneKind::kBoxes, seed);
      Case c;
      c.request.scans = *SimulateScans(scene.scene, SickS3000(), 10, Rng::Derive(seed, 1));
      c.request.prior = scene.prior;
      c.request.search = scene.search;
      c.image = renderer
                    .Render(scene.scene, DrawAppearance(scene.scene, seed, look), SiteLight(seed),
                            Rng::Derive(seed, 2))
                    ->bgr;
      c.averaged = *AverageScans(c.request.scans);
      cases.push_back(std::move(c));
    }
  }
};

const MixtureFixture& SharedMixture() {
  static const MixtureFixture* fixture = new MixtureFixture();
  return *fixture;
}

std::shared_ptr<ColourPointFilter> MakeFilter(const Fixture& f, const Case& c) {
  return *ColourPointFilter::Create(f.calibration, c.image, f.colour, ColourFilterOptions(), f.euro,
                                    c.request.prior, c.request.search);
}

// The fusion step itself: filter construction (white balance) and KeepBeams.
void BM_ColourFilter(benchmark::State& state) {
  const Fixture& f = Shared();
  static size_t i = 0;
  for (auto _ : state) {
    const Case& c = f.cases[i++ % f.cases.size()];
    benchmark::DoNotOptimize(MakeFilter(f, c)->KeepBeams(c.averaged));
  }
}
// One iteration per scene and repetition: the median aggregate is the
// median over single fusions.
BENCHMARK(BM_ColourFilter)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->Repetitions(kScenes * 4)
    ->ReportAggregatesOnly(true);

void BM_Localize(benchmark::State& state) {
  const Fixture& f = Shared();
  const bool vision = state.range(0) != 0;
  const Localizer localizer{LocalizerOptions{}};
  static size_t i = 0;
  for (auto _ : state) {
    const Case& c = f.cases[i++ % f.cases.size()];
    LocalizeRequest request = c.request;
    if (vision) request.point_filter = MakeFilter(f, c);
    benchmark::DoNotOptimize(localizer.Localize(request, f.euro));
  }
}
BENCHMARK(BM_Localize)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("vision")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->Repetitions(kScenes * 2)
    ->ReportAggregatesOnly(true);

// The fusion step with the learned mixture model.
void BM_ColourFilterMixture(benchmark::State& state) {
  const MixtureFixture& f = SharedMixture();
  static size_t i = 0;
  for (auto _ : state) {
    const Case& c = f.cases[i++ % f.cases.size()];
    benchmark::DoNotOptimize(ColourPointFilter::Create(f.calibration, c.image, f.colour,
                                                       ColourFilterOptions(), f.euro,
                                                       c.request.prior, c.request.search)
                                 .value()
                                 ->KeepBeams(c.averaged));
  }
}
BENCHMARK(BM_ColourFilterMixture)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->Repetitions(kScenes * 4)
    ->ReportAggregatesOnly(true);

// A whole localization through LocalizeWithVision with the mixture model.
void BM_LocalizeWithVision(benchmark::State& state) {
  const MixtureFixture& f = SharedMixture();
  const Localizer localizer{LocalizerOptions{}};
  static size_t i = 0;
  for (auto _ : state) {
    const Case& c = f.cases[i++ % f.cases.size()];
    benchmark::DoNotOptimize(LocalizeWithVision(
        localizer, c.request, f.euro,
        *ColourPointFilter::Create(f.calibration, c.image, f.colour, ColourFilterOptions(), f.euro,
                                   c.request.prior, c.request.search)));
  }
}
BENCHMARK(BM_LocalizeWithVision)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->Repetitions(kScenes * 2)
    ->ReportAggregatesOnly(true);

// `palletctl calibrate colour` on 12 images without the file reading: 12
// LIDAR-alone localizations, the masks and the k-means mixtures.
void BM_CalibrateColour(benchmark::State& state) {
  const MixtureFixture& f = SharedMixture();
  for (auto _ : state) {
    benchmark::DoNotOptimize(CalibrateColour(Localizer(LocalizerOptions{}), f.calibration, f.euro,
                                             f.samples, ColourCalibrationOptions()));
  }
}
BENCHMARK(BM_CalibrateColour)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->Repetitions(3)
    ->ReportAggregatesOnly(true);

}  // namespace
}  // namespace palletdock
