#include "core/sim/lidar_simulator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

namespace palletdock {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// No-returns written as a finite range stay no-returns (they exceed
// range_max) and survive formats without NaN, such as JSON.
constexpr double kNoReturnBeyondMax = 1.0;

// Traces one beam: its central ray and `spec.footprint_rays` rays spread
// evenly across the footprint, from one edge of the exit aperture and
// divergence cone to the other.
BeamFootprint TraceBeam(const SceneOutlines& outlines, const ScannerSpec& spec,
                        const Pose2d& sensor, double beam_angle) {
  const double range_max = spec.beams.range_max;
  auto cast = [&](const Eigen::Vector2d& origin, double angle) -> std::optional<RayHit> {
    Ray2d ray;
    ray.origin = origin;
    ray.direction = Eigen::Vector2d(std::cos(angle), std::sin(angle));
    const auto hit = outlines.Cast(ray);
    if (!hit || hit->range > range_max) return std::nullopt;
    return hit;
  };

  const double angle = sensor.theta + beam_angle;
  const Eigen::Vector2d origin = sensor.Translation();
  const Eigen::Vector2d lateral(-std::sin(angle), std::cos(angle));

  BeamFootprint footprint;
  const auto center = cast(origin, angle);
  footprint.center_range = center ? center->range : kNaN;

  std::vector<RayHit> hits;
  hits.reserve(spec.footprint_rays);
  for (int j = 0; j < spec.footprint_rays; ++j) {
    const double t = static_cast<double>(j) / (spec.footprint_rays - 1) - 0.5;
    const auto hit =
        cast(origin + t * spec.exit_beam_width * lateral, angle + t * spec.beam_divergence);
    if (hit) hits.push_back(*hit);
  }
  if (center) hits.push_back(*center);
  footprint.near_range = footprint.far_range = kNaN;
  if (hits.empty()) return footprint;
  footprint.near_range = footprint.far_range = hits.front().range;
  for (const RayHit& h : hits) {
    footprint.near_range = std::min(footprint.near_range, h.range);
    footprint.far_range = std::max(footprint.far_range, h.range);
  }
  // A real depth discontinuity is two different solids at clearly different
  // ranges. Two faces of one convex solid meet continuously, and one surface
  // at grazing incidence spreads in range without any edge.
  for (size_t a = 0; a < hits.size() && !footprint.depth_edge; ++a) {
    for (size_t b = a + 1; b < hits.size(); ++b) {
      if (hits[a].solid != hits[b].solid &&
          std::abs(hits[a].range - hits[b].range) > spec.mixed_pixel_min_separation) {
        footprint.depth_edge = true;
        break;
      }
    }
  }
  return footprint;
}

}  // namespace

StatusOr<LidarSimulator> LidarSimulator::Create(const Scene& scene, const ScannerSpec& spec,
                                                const Pose2d& sensor_pose) {
  if (Status s = scene.Validate(); !s.ok()) return s.WithContext("scene");
  std::string error;
  if (!spec.IsValid(&error)) return Status::InvalidArgument("scanner." + error);
  if (!sensor_pose.IsFinite()) return Status::InvalidArgument("sensor_pose: not finite");

  const SceneOutlines outlines = scene.Outlines();
  std::vector<BeamFootprint> footprints;
  footprints.reserve(spec.beams.beam_count);
  for (int i = 0; i < spec.beams.beam_count; ++i) {
    footprints.push_back(TraceBeam(outlines, spec, sensor_pose, spec.beams.BeamAngle(i)));
  }
  return LidarSimulator(spec, std::move(footprints));
}

double LidarSimulator::NoReturn() const {
  return spec_.no_return_as_nan ? kNaN : spec_.beams.range_max + kNoReturnBeyondMax;
}

LaserScan LidarSimulator::Scan(Rng& rng, double stamp) const {
  LaserScan scan;
  scan.angle_min = spec_.beams.angle_min;
  scan.angle_increment = spec_.beams.angle_increment;
  scan.range_min = spec_.beams.range_min;
  scan.range_max = spec_.beams.range_max;
  scan.stamp = stamp;
  scan.ranges.reserve(footprints_.size());
  for (const BeamFootprint& beam : footprints_) {
    double range = beam.center_range;
    // A pulse whose footprint lies on two surfaces comes back as one smeared
    // echo; where the receiver times it depends on how the energy splits, so
    // the range falls anywhere between the two and flickers scan to scan.
    const bool mixable =
        beam.depth_edge && beam.far_range - beam.near_range <= spec_.mixed_pixel_max_separation;
    if (mixable && rng.Bernoulli(spec_.mixed_pixel_probability)) {
      range = beam.near_range + rng.Uniform() * (beam.far_range - beam.near_range);
    }
    if (std::isnan(range) || rng.Bernoulli(spec_.dropout_probability)) {
      scan.ranges.push_back(NoReturn());
      continue;
    }
    range = range * (1.0 + spec_.range_scale_error) + spec_.range_offset;
    range += spec_.range_sigma * rng.Normal();
    if (spec_.range_quantization > 0.0) {
      // Dividing by the inverse unit keeps decimal units exact in print
      // (4.6, not 4.6000000000000005 as 460 * 0.01 gives).
      const double per_metre = 1.0 / spec_.range_quantization;
      range = std::round(range * per_metre) / per_metre;
    }
    if (range < spec_.beams.range_min || range > spec_.beams.range_max) range = NoReturn();
    scan.ranges.push_back(range);
  }
  return scan;
}

StatusOr<std::vector<LaserScan>> SimulateScans(const Scene& scene, const ScannerSpec& spec,
                                               int count, std::uint64_t seed,
                                               const Pose2d& sensor_pose) {
  if (count < 1 || count > kMaxSimulatedScans)
    return Status::InvalidArgument("count: must be in [1, " + std::to_string(kMaxSimulatedScans) +
                                   "]");
  auto simulator = LidarSimulator::Create(scene, spec, sensor_pose);
  if (!simulator.ok()) return simulator.status();
  Rng rng(seed);
  std::vector<LaserScan> scans;
  scans.reserve(count);
  for (int k = 0; k < count; ++k) scans.push_back(simulator->Scan(rng, k * spec.scan_period));
  return scans;
}

}  // namespace palletdock
