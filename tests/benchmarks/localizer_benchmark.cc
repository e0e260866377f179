// Localizer speed on simulated S3000 scenes (761 beams), one core.
// Run: build/tests/benchmarks/localizer_benchmark
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <vector>

#include "core/common/random.h"
#include "core/geometry/segment2d.h"
#include "core/localize/energy_function.h"
#include "core/localize/localizer.h"
#include "core/localize/model_distance_field.h"
#include "core/model/builtin_models.h"
#include "core/scan/scan_averaging.h"
#include "core/scan/scan_points.h"
#include "core/sim/lidar_simulator.h"
#include "core/sim/scanner.h"
#include "core/sim/scene_generator.h"
#include "proto/convert/request_files.h"

namespace palletdock {
namespace {

constexpr int kScenes = 64;

std::vector<LocalizeRequest> Requests(SceneKind kind, bool with_prior,
                                      const std::string& scanner = "s3000", int scans = 10) {
  SceneGeneratorOptions options;
  options.scanner = *ScannerByName(scanner);
  std::vector<LocalizeRequest> requests;
  for (int k = 0; k < kScenes; ++k) {
    const GeneratedScene scene = *GenerateScene(kind, 9000 + k, options);
    LocalizeRequest r;
    r.scans = *SimulateScans(scene.scene, options.scanner, scans, Rng::Derive(9000 + k, 1));
    if (with_prior) r.prior = scene.prior;
    r.search = scene.search;
    requests.push_back(std::move(r));
  }
  return requests;
}

// Cycles through the scenes so the statistics (median, p99 via repetitions)
// cover many pallet layouts, as the paper's timings do.
void Run(benchmark::State& state, const std::vector<LocalizeRequest>& requests) {
  if (requests.empty()) {
    state.SkipWithError("no requests");
    return;
  }
  const PalletModel euro = *BuiltinModel("euro");
  const Localizer localizer{LocalizerOptions{}};
  size_t i = 0;
  int accepted = 0;
  std::vector<double> seconds;
  for (auto _ : state) {
    const auto started = std::chrono::steady_clock::now();
    const auto r = localizer.Localize(requests[i++ % requests.size()], euro);
    seconds.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
    accepted += r.ok() && r->accepted;
    benchmark::DoNotOptimize(r);
  }
  // Per-request percentiles: the bars are on the median and p99 of
  // single localizations, which the iteration mean does not show.
  std::sort(seconds.begin(), seconds.end());
  state.counters["p50_ms"] = 1e3 * seconds[seconds.size() / 2];
  state.counters["p99_ms"] = 1e3 * seconds[std::min(seconds.size() - 1, seconds.size() * 99 / 100)];
  state.counters["accepted_ratio"] = static_cast<double>(accepted) / state.iterations();
}

void Run(benchmark::State& state, SceneKind kind, bool with_prior) {
  Run(state, Requests(kind, with_prior));
}

void BM_LocalizeWithPrior_10x761(benchmark::State& state) { Run(state, SceneKind::kClean, true); }
void BM_LocalizeWithPriorBoxes_10x761(benchmark::State& state) {
  Run(state, SceneKind::kBoxes, true);
}
void BM_Detect_10x761_5m(benchmark::State& state) { Run(state, SceneKind::kClean, false); }
// Detection as on real warehouse scans: a worn pallet, the field S3000, 4 scans.
void BM_DetectWornField_4x761_5m(benchmark::State& state) {
  Run(state, Requests(SceneKind::kWorn, false, "s3000-field", 4));
}

// Real scans, when PALLETDOCK_REAL_REQUESTS names a directory of request
// files (tests/real/pdt_requests.py writes them from the public PDT data,
// which is never committed); skipped otherwise.
void BM_DetectRealRequests(benchmark::State& state) {
  std::vector<LocalizeRequest> requests;
  if (const char* dir = std::getenv("PALLETDOCK_REAL_REQUESTS")) {
    std::vector<std::string> paths;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
      const std::string name = entry.path().filename().string();
      if (entry.path().extension() == ".json" && name.find(".frame") == std::string::npos &&
          name.rfind("class1-", 0) == 0)
        paths.push_back(entry.path().string());
    }
    std::sort(paths.begin(), paths.end());
    for (const std::string& path : paths) {
      StatusOr<LocalizeFile> file = ReadLocalizeRequestFile(path);
      if (file.ok()) requests.push_back(*file->request);
    }
  }
  if (requests.empty()) {
    state.SkipWithError("set PALLETDOCK_REAL_REQUESTS to a directory of class1-*.json requests");
    return;
  }
  Run(state, requests);
}

// The two ways of computing eq. (1) the localizer issue asks to compare: the
// distance field it uses, against exact distances to the visible faces with
// an early out for points beyond the model's reach. Both over the points of a
// clean scene's search region, at trial poses near the truth.
struct EnergyScene {
  std::vector<Eigen::Vector2d> points;
  std::vector<Pose2d> poses;
};

EnergyScene MakeEnergyScene() {
  SceneGeneratorOptions options;
  const GeneratedScene scene = *GenerateScene(SceneKind::kClean, 4242, options);
  const auto scans = *SimulateScans(scene.scene, options.scanner, 10, Rng::Derive(4242, 1));
  const PalletModel euro = *BuiltinModel("euro");
  EnergyScene out;
  for (const ScanPoint& p : CropToCircle(ToPoints(*AverageScans(scans), 0.01),
                                         scene.prior->Translation(), 1.0 + euro.BoundingRadius()))
    out.points.push_back(p.position);
  Rng rng(1);
  for (int i = 0; i < 256; ++i) {
    out.poses.push_back({scene.target->x + rng.Normal(0.0, 0.05),
                         scene.target->y + rng.Normal(0.0, 0.05),
                         scene.target->theta + rng.Normal(0.0, 0.05)});
  }
  return out;
}

double ExactEnergy(const PalletModel& model, const std::vector<Eigen::Vector2d>& points,
                   const Pose2d& pose, double sigma) {
  const Eigen::Vector2d sensor = pose.InverseTransform(Eigen::Vector2d::Zero());
  const double reach = model.BoundingRadius() + 9.2 * sigma;
  double sum = 0.0;
  for (const Eigen::Vector2d& p : points) {
    if ((p - pose.Translation()).squaredNorm() > reach * reach) continue;  // early out
    const Eigen::Vector2d q = pose.InverseTransform(p);
    double best = 9.2 * sigma;
    for (const Segment2d& face : model.segments()) {
      if (face.normal.dot(sensor - face.a) <= 0.0) continue;
      best = std::min(best, DistanceToSegment(q, face));
    }
    if (best < 9.2 * sigma) sum += std::exp(-best / sigma);
  }
  return -sum / sigma;
}

void BM_EnergyDistanceField(benchmark::State& state) {
  const EnergyScene scene = MakeEnergyScene();
  const PalletModel euro = *BuiltinModel("euro");
  const ModelDistanceField field(euro, 0.01, 0.3);
  const EnergyFunction energy(field, scene.points, 0.06, 1.0);
  size_t i = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(energy.Evaluate(scene.poses[i++ % scene.poses.size()]));
  state.counters["points"] = static_cast<double>(scene.points.size());
}

void BM_EnergyExactSegments(benchmark::State& state) {
  const EnergyScene scene = MakeEnergyScene();
  const PalletModel euro = *BuiltinModel("euro");
  size_t i = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(
        ExactEnergy(euro, scene.points, scene.poses[i++ % scene.poses.size()], 0.06));
  state.counters["points"] = static_cast<double>(scene.points.size());
}

BENCHMARK(BM_EnergyDistanceField);
BENCHMARK(BM_EnergyExactSegments);
BENCHMARK(BM_LocalizeWithPrior_10x761)->Unit(benchmark::kMillisecond)->Iterations(640);
BENCHMARK(BM_LocalizeWithPriorBoxes_10x761)->Unit(benchmark::kMillisecond)->Iterations(640);
BENCHMARK(BM_Detect_10x761_5m)->Unit(benchmark::kMillisecond)->Iterations(320);
BENCHMARK(BM_DetectWornField_4x761_5m)->Unit(benchmark::kMillisecond)->Iterations(320);
BENCHMARK(BM_DetectRealRequests)->Unit(benchmark::kMillisecond)->Iterations(340);

}  // namespace
}  // namespace palletdock
