#ifndef PALLETDOCK_TESTS_LOCALIZE_ENERGY_FIXTURE_H_
#define PALLETDOCK_TESTS_LOCALIZE_ENERGY_FIXTURE_H_

#include <Eigen/Core>
#include <vector>

#include "core/common/random.h"
#include "core/geometry/pose2d.h"
#include "core/localize/energy_function.h"
#include "core/localize/model_distance_field.h"
#include "core/model/builtin_models.h"
#include "core/sim/lidar_simulator.h"
#include "core/sim/scanner.h"

namespace palletdock {

// The scan points of a EUR pallet standing at a known `truth` (LIDAR frame),
// as a noise-free S3000 sees it from the origin: the energy of eq. (1) over
// them is lowest at `truth`, which the ray caster (not the localizer) placed.
struct KnownPalletScene {
  Pose2d truth;
  PalletModel model = *BuiltinModel("euro");
  std::vector<Eigen::Vector2d> points;

  explicit KnownPalletScene(const Pose2d& pose) : truth(pose) {
    Scene scene;
    scene.pallets.push_back({model, truth});
    ScannerSpec spec = SickS3000();
    spec.range_sigma = 0.0;
    spec.range_scale_error = 0.0;
    spec.range_offset = 0.0;
    spec.range_quantization = 0.0;
    spec.dropout_probability = 0.0;
    spec.mixed_pixel_probability = 0.0;
    const StatusOr<LidarSimulator> lidar = LidarSimulator::Create(scene, spec, Pose2d{});
    if (!lidar.ok()) return;
    Rng rng(1);
    const LaserScan scan = lidar->Scan(rng, 0.0);
    for (int i = 0; i < static_cast<int>(scan.ranges.size()); ++i) {
      if (!scan.IsReturn(i)) continue;
      const double a = scan.BeamAngle(i), r = scan.ranges[i];
      points.emplace_back(r * std::cos(a), r * std::sin(a));
    }
  }
};

}  // namespace palletdock

#endif  // PALLETDOCK_TESTS_LOCALIZE_ENERGY_FIXTURE_H_
