#include "core/localize/acceptance_test.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "core/geometry/angle.h"
#include "core/geometry/ray_cast.h"
#include "core/model/model_deviation.h"

namespace palletdock {
namespace {

// How far (metres, across the beams) the coupling looks for the nearest real
// point. Couples farther than this still count as unmatched; only the paper's
// centroid shift would have used them, and it needs no more reach than this.
constexpr double kCouplingReach = 0.30;

// A block counts as seen when at least this many of its simulated points
// are matched.
constexpr int kMinPointsPerSeenBlock = 2;

// Cosine of the steepest incidence at which a beam passing through a face is
// counted as passing through the block.
constexpr double kMinSeeThroughIncidence = 0.5;

// Whether `q` (pallet frame) lies within the footprint (along x up to
// `margin` beyond it: the mouth of an opening is in the front face's plane)
// but farther than `margin` from every block.
bool InOpening(const PalletModel& model, const Eigen::Vector2d& q, double margin) {
  if (q.x() < model.min_x() - margin || q.x() > model.max_x() + margin ||
      q.y() < model.min_y() + margin || q.y() > model.max_y() - margin)
    return false;
  for (const PalletBlock& b : model.blocks()) {
    if (std::abs(q.x() - b.x) < 0.5 * b.depth + margin &&
        std::abs(q.y() - b.y) < 0.5 * b.width + margin)
      return false;
  }
  return true;
}

// Unit directions of the beams, computed once per beam a test looks at: the
// coupling looks at dozens of beams about each simulated one, and a sine and
// cosine per look were a sixth of a real detection's time.
class BeamDirections {
 public:
  explicit BeamDirections(const BeamGeometry& g)
      : g_(g), directions_(g.beam_count), known_(g.beam_count, false) {}
  const Eigen::Vector2d& operator()(int beam) {
    if (!known_[beam]) {
      const double a = g_.BeamAngle(beam);
      directions_[beam] = {std::cos(a), std::sin(a)};
      known_[beam] = true;
    }
    return directions_[beam];
  }

 private:
  const BeamGeometry& g_;
  std::vector<Eigen::Vector2d> directions_;
  std::vector<bool> known_;
};

}  // namespace

std::vector<int> AcceptanceResult::BlocksMatched() const {
  std::vector<int> blocks;
  for (size_t b = 0; b < matched_per_block.size(); ++b) {
    if (matched_per_block[b] >= kMinPointsPerSeenBlock) blocks.push_back(static_cast<int>(b));
  }
  return blocks;
}

AcceptanceResult TestAcceptance(const PalletModel& model, const Pose2d& pose,
                                const AveragedScan& scan, const AcceptanceOptions& options) {
  AcceptanceResult result;
  const BeamGeometry& g = scan.geometry;
  // Only faces that look towards the sensor can be the first hit of a beam.
  std::vector<Segment2d> segments;
  std::vector<int> block_of_segment;
  const std::vector<Segment2d> all_segments = model.SegmentsAt(pose);
  for (size_t k = 0; k < all_segments.size(); ++k) {
    if (all_segments[k].normal.dot(-all_segments[k].a) > 0.0) {
      segments.push_back(all_segments[k]);
      block_of_segment.push_back(static_cast<int>(k / 4));  // four faces per block
    }
  }
  std::vector<int>& matched_per_block = result.matched_per_block;
  matched_per_block.assign(model.blocks().size(), 0);
  std::vector<int> simulated_per_block(model.blocks().size(), 0);
  std::vector<int> see_through_per_block(model.blocks().size(), 0);

  // Only beams whose bearing falls within the model's angular extent can hit
  // it. Bearings are taken relative to the pose's bearing to stay clear of
  // the +-pi seam.
  const double centre_bearing = std::atan2(pose.y, pose.x);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  const double distance = pose.Translation().norm();
  if (distance <= model.BoundingRadius()) {
    lo = -kPi;
    hi = kPi;  // the sensor is inside the pallet's reach: every beam may hit it
  } else {
    for (const double x : {model.min_x(), model.max_x()}) {
      for (const double y : {model.min_y(), model.max_y()}) {
        const Eigen::Vector2d c = pose.Transform({x, y});
        const double b = AngleDifference(std::atan2(c.y(), c.x()), centre_bearing);
        lo = std::min(lo, b);
        hi = std::max(hi, b);
      }
    }
  }

  BeamDirections direction(g);
  auto BeamPoint = [&direction](const BeamGeometry&, int beam, double range) -> Eigen::Vector2d {
    return range * direction(beam);
  };
  Eigen::Vector2d offset_sum = Eigen::Vector2d::Zero();
  int coupled = 0;
  for (int i = 0; i < g.beam_count; ++i) {
    const double rel = AngleDifference(g.BeamAngle(i), centre_bearing);
    if (rel < lo - g.angle_increment || rel > hi + g.angle_increment) continue;
    const Ray2d ray{Eigen::Vector2d::Zero(), direction(i)};
    std::optional<double> hit;
    int hit_block = -1;
    int hit_segment = -1;
    for (size_t k = 0; k < segments.size(); ++k) {
      const auto t = IntersectSegment(ray, segments[k]);
      if (t && (!hit || *t < *hit)) {
        hit = t;
        hit_block = block_of_segment[k];
        hit_segment = static_cast<int>(k);
      }
    }
    // A beam whose return the point filter removed hit something that is
    // not the pallet (vision says so). Nearer than the model, or where the
    // model has nothing, it is evidence neither way. Beyond the model's face
    // it is: the beam went through where the pose puts a block, whatever it
    // met behind (the neighbour a pose straddling two pallets was fitted to).
    if (scan.IsFiltered(i)) {
      const bool inside_model_range = hit && *hit >= g.range_min && *hit <= g.range_max;
      if (inside_model_range && !scan.removed_ranges.empty() &&
          scan.removed_ranges[i] > *hit + options.match_distance) {
        ++result.simulated_points;
        ++result.see_through;
        ++simulated_per_block[hit_block];
        ++see_through_per_block[hit_block];
        result.simulated.push_back(BeamPoint(g, i, *hit));
        result.simulated_matched.push_back(false);
      }
      continue;
    }
    if (!hit || *hit < g.range_min || *hit > g.range_max) {
      // The beam passes through the pallet's openings: a real return inside
      // the footprint, away from every block, is something solid where the
      // fork pockets are (a wall or a crate face the pose was fitted to).
      if (scan.IsReturn(i) &&
          InOpening(model, pose.InverseTransform(BeamPoint(g, i, scan.ranges[i])),
                    options.match_distance)) {
        ++result.simulated_points;
        ++result.in_openings;
        result.simulated.push_back(BeamPoint(g, i, scan.ranges[i]));
        result.simulated_matched.push_back(false);
      }
      continue;
    }
    // A beam whose real return is nearer than the model, from something
    // beside the pallet (a box shadowing a side face), shows a part of the
    // model that cannot be seen: no evidence either way. A nearer return
    // from within the pallet's width is evidence against the pose: inside
    // the footprint a real pallet is empty (its fork openings), and in front
    // of the face it would be the very thing the forks must not hit; a wall,
    // a box face or the real pallet's front row seen by a pose shifted back
    // all land there.
    if (scan.IsReturn(i) && scan.ranges[i] < *hit - options.match_distance) {
      const Eigen::Vector2d q = pose.InverseTransform(BeamPoint(g, i, scan.ranges[i]));
      const double m = options.match_distance;
      const bool within_width = q.y() > model.min_y() - m && q.y() < model.max_y() + m;
      if (!within_width) {
        ++result.occluded_points;
        continue;
      }
    }
    const Eigen::Vector2d simulated = BeamPoint(g, i, *hit);
    // A beam meeting a face at a grazing angle often returns nothing or
    // passes its chamfered edge on a real block: only beams within 60 deg of
    // the face's normal are evidence that the block is not there.
    const bool passes = scan.IsReturn(i) && scan.ranges[i] > *hit + options.match_distance &&
                        std::abs(ray.direction.dot(segments[hit_segment].normal)) >=
                            kMinSeeThroughIncidence;
    ++result.simulated_points;
    ++simulated_per_block[hit_block];
    if (passes) {
      ++result.see_through;
      ++see_through_per_block[hit_block];
    }

    const int reach = static_cast<int>(std::ceil(kCouplingReach / (*hit * g.angle_increment))) + 1;
    double best = std::numeric_limits<double>::infinity();
    Eigen::Vector2d best_point = Eigen::Vector2d::Zero();
    for (int j = std::max(0, i - reach); j <= std::min(g.beam_count - 1, i + reach); ++j) {
      if (!scan.IsReturn(j)) continue;
      const Eigen::Vector2d real = BeamPoint(g, j, scan.ranges[j]);
      const double d = (real - simulated).norm();
      if (d < best) {
        best = d;
        best_point = real;
      }
    }
    if (best <= options.match_distance) {
      ++result.matched_points;
      ++matched_per_block[hit_block];
    }
    result.simulated.push_back(simulated);
    result.simulated_matched.push_back(best <= options.match_distance);
    if (best <= kCouplingReach) {
      offset_sum += best_point - simulated;
      ++coupled;
    }
  }
  if (coupled > 0) result.centroid_offset = offset_sum / coupled;

  // Beams passing through where the pose puts a block count against it only
  // where they are most of that block's beams: the block is then not where
  // the pose has it (a pose straddling a gap, a wall seen through an
  // opening). A real block narrower than drawn lets some edge beams pass and
  // is still there. A block behind the front row that the beams mostly pass
  // through may be missing or displaced on this pallet (broken, repaired, a
  // non-EPAL copy): it leaves the tally, for at most a third of those
  // blocks. The front row, which the forks meet, is never excused.
  const std::vector<BlockRow> rows = BlockRows(model);
  std::vector<bool> front(model.blocks().size(), false);
  for (const int b : rows.front().blocks) front[b] = true;
  const int behind = static_cast<int>(model.blocks().size() - rows.front().blocks.size());
  std::vector<std::pair<double, int>> absent;  // (share passed through, block)
  int passed_through = 0;
  for (size_t b = 0; b < model.blocks().size(); ++b) {
    if (simulated_per_block[b] == 0 ||
        see_through_per_block[b] < 0.5 * simulated_per_block[b])
      continue;
    if (front[b] || simulated_per_block[b] < kMinPointsPerSeenBlock) {
      passed_through += see_through_per_block[b];
    } else {
      absent.push_back(
          {static_cast<double>(see_through_per_block[b]) / simulated_per_block[b], static_cast<int>(b)});
    }
  }
  std::sort(absent.rbegin(), absent.rend());
  std::vector<int> row_of(model.blocks().size(), 0);
  for (size_t r = 0; r < rows.size(); ++r)
    for (const int b : rows[r].blocks) row_of[b] = static_cast<int>(r);
  std::vector<bool> row_excused(rows.size(), false);
  for (size_t k = 0; k < absent.size(); ++k) {
    const int b = absent[k].second;
    if (static_cast<int>(result.missing_blocks.size()) >= behind / 3 || row_excused[row_of[b]]) {
      passed_through += see_through_per_block[b];
      continue;
    }
    row_excused[row_of[b]] = true;
    result.missing_blocks.push_back(b);
    result.simulated_points -= simulated_per_block[b];
    result.matched_points -= matched_per_block[b];
    matched_per_block[b] = 0;
  }
  result.see_through = passed_through;
  if (result.simulated_points > 0) {
    result.match_ratio = static_cast<double>(result.matched_points) / result.simulated_points;
  }

  for (const int matched : matched_per_block) {
    if (matched >= kMinPointsPerSeenBlock) ++result.blocks_seen;
  }
  const int blocks_needed =
      std::min<int>(options.min_blocks_seen, static_cast<int>(model.blocks().size()));
  // Every row the pose shows must be there: a wall, a rack or a box front
  // matches one or two rows of a pallet's pattern, a real pallet shows the
  // rows behind its front through the fork openings as well.
  int missing_row = -1;
  for (size_t r = 0; r < rows.size() && missing_row < 0; ++r) {
    int simulated = 0, matched_blocks = 0;
    for (const int b : rows[r].blocks) {
      // An excused block was in view too: a row of excused and unmatched
      // blocks is a row that is not there.
      simulated += simulated_per_block[b];
      if (std::find(result.missing_blocks.begin(), result.missing_blocks.end(), b) !=
          result.missing_blocks.end())
        continue;
      matched_blocks += matched_per_block[b] >= kMinPointsPerSeenBlock;
    }
    if (simulated >= kMinPointsPerSeenBlock && matched_blocks == 0)
      missing_row = static_cast<int>(r);
  }
  if (missing_row >= 0) {
    result.reason = "row " + std::to_string(missing_row) +
                    " of the model's block rows would be in view but none of its blocks matched";
  } else if (result.blocks_seen < blocks_needed) {
    result.reason = "only " + std::to_string(result.blocks_seen) +
                    " of the model's blocks matched (need " + std::to_string(blocks_needed) +
                    "): one flat face is not a pallet";
  } else if (result.simulated_points < options.min_visible_points ||
             result.simulated_points < options.min_unoccluded_ratio *
                                           (result.simulated_points + result.occluded_points)) {
    result.reason = "only " + std::to_string(result.simulated_points) +
                    " model points would be visible at the pose (" +
                    std::to_string(result.occluded_points) +
                    " hidden behind nearer returns; need " +
                    std::to_string(options.min_visible_points) + " and enough of it unhidden)";
  } else if (result.match_ratio < options.min_match_ratio) {
    char buffer[160];
    std::snprintf(buffer, sizeof(buffer),
                  "match ratio %.2f below %.2f (%d of %d simulated points within %.3f m)",
                  result.match_ratio, options.min_match_ratio, result.matched_points,
                  result.simulated_points, options.match_distance);
    result.reason = buffer;
  } else if (result.see_through >
             options.max_see_through_ratio * static_cast<double>(result.simulated_points)) {
    result.reason =
        std::to_string(result.see_through) + " beams pass through where the model has a block";
  } else {
    result.accepted = true;
  }
  return result;
}

}  // namespace palletdock
