#include "core/localize/acceptance_check.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <vector>

#include "core/geometry/angle.h"
#include "core/geometry/ray_cast.h"
#include "core/model/fork_openings.h"
#include "core/model/model_deviation.h"
#include "core/planning/approach_corridor.h"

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

// Whether `q` (pallet frame) lies in a fork pocket: within the footprint
// (along x up to `margin` beyond it: the mouth of an opening is in the front
// face's plane) and farther than `margin` from every block's column. Between
// the blocks of one column a real pallet has its bottom and stringer boards,
// which a scan plane low or tilted enough cuts (real scans show them as lines
// joining a column's blocks); the pockets between the columns, where the
// forks go, are empty.
bool InOpening(const PalletModel& model, const Eigen::Vector2d& q, double margin) {
  if (q.x() < model.min_x() - margin || q.x() > model.max_x() + margin ||
      q.y() < model.min_y() + margin || q.y() > model.max_y() - margin)
    return false;
  for (const PalletBlock& b : model.blocks()) {
    if (std::abs(q.y() - b.y) < 0.5 * b.width + margin) return false;
  }
  return true;
}

// Whether `q` (pallet frame) lies between two blocks of one column, where
// its boards are: a return there that hides a block behind it is the
// pallet's own board, not something in front of the pallet.
bool OnAColumnBoard(const PalletModel& model, const Eigen::Vector2d& q, double margin) {
  // A board is thin: its returns lie within the gate of the column's centre
  // line, where a box or a crate face would spread across the column.
  for (const PalletBlock& a : model.blocks()) {
    if (std::abs(q.y() - a.y) >= margin || q.x() <= a.x + 0.5 * a.depth) continue;
    for (const PalletBlock& b : model.blocks()) {
      if (b.x > a.x && std::abs(b.y - a.y) < 0.5 * std::min(a.width, b.width) &&
          q.x() < b.x - 0.5 * b.depth && std::abs(q.y() - b.y) < margin)
        return true;
    }
  }
  return false;
}

// How far `point`, on `face`, lies from the nearer of the face's two ends.
double DistanceToNearerEnd(const Eigen::Vector2d& point, const Segment2d& face) {
  return std::min((point - face.a).norm(), (point - face.b).norm());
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

namespace {

// The faces of the model at `pose` that look towards the sensor (only they
// can be the first hit of a beam), each with its block.
struct VisibleFaces {
  std::vector<Segment2d> segments;
  std::vector<int> block;
};

VisibleFaces FacesTowardsSensor(const PalletModel& model, const Pose2d& pose) {
  VisibleFaces faces;
  const std::vector<Segment2d> all_segments = model.SegmentsAt(pose);
  for (size_t k = 0; k < all_segments.size(); ++k) {
    if (all_segments[k].normal.dot(-all_segments[k].a) > 0.0) {
      faces.segments.push_back(all_segments[k]);
      faces.block.push_back(static_cast<int>(k / 4));  // four faces per block
    }
  }
  return faces;
}

// The bearings (relative to the pose's own bearing, clear of the +-pi seam)
// within which a beam can hit the model.
struct BearingWindow {
  double centre = 0.0;
  double lo = 0.0;
  double hi = 0.0;
};

BearingWindow ModelBearings(const PalletModel& model, const Pose2d& pose) {
  BearingWindow w;
  w.centre = std::atan2(pose.y, pose.x);
  if (pose.Translation().norm() <= model.BoundingRadius()) {
    w.lo = -kPi;  // the sensor is inside the pallet's reach: every beam may hit it
    w.hi = kPi;
    return w;
  }
  w.lo = std::numeric_limits<double>::infinity();
  w.hi = -w.lo;
  for (const double x : {model.min_x(), model.max_x()}) {
    for (const double y : {model.min_y(), model.max_y()}) {
      const Eigen::Vector2d c = pose.Transform({x, y});
      const double b = AngleDifference(std::atan2(c.y(), c.x()), w.centre);
      w.lo = std::min(w.lo, b);
      w.hi = std::max(w.hi, b);
    }
  }
  return w;
}

// The ray cast's tally while the beams are cast: per block, the simulated
// points, the matched ones and the beams that passed through.
struct Tally {
  explicit Tally(size_t blocks)
      : simulated(blocks, 0),
        see_through(blocks, 0),
        reached(blocks, 0),
        reached_filtered(blocks, 0) {}
  std::vector<int> simulated;
  std::vector<int> see_through;
  // Beams whose first model hit is on the block, hidden behind nearer
  // returns or not: the model's own geometry puts the block in view; and
  // those of them whose return a point filter removed.
  std::vector<int> reached;
  std::vector<int> reached_filtered;
  Eigen::Vector2d offset_sum = Eigen::Vector2d::Zero();
  int coupled = 0;
};

// Everything one test needs about the scene, the model and the pose.
struct Caster {
  const PalletModel& model;
  const Pose2d& pose;
  const PoseTransform& transform;  // the pose's, its sine and cosine once for every beam
  const AveragedScan& scan;
  const AcceptanceOptions& options;
  const VisibleFaces& faces;
  BeamDirections& direction;
  AcceptanceResult& result;
  Tally& tally;

  Eigen::Vector2d BeamPoint(int beam, double range) { return range * direction(beam); }

  // The nearest model face along beam i: its range, face and block.
  bool FirstHit(int i, double* range, int* segment) {
    const Ray2d ray{Eigen::Vector2d::Zero(), direction(i)};
    std::optional<double> hit;
    for (size_t k = 0; k < faces.segments.size(); ++k) {
      const auto t = IntersectSegment(ray, faces.segments[k]);
      if (t && (!hit || *t < *hit)) {
        hit = t;
        *segment = static_cast<int>(k);
      }
    }
    if (!hit) return false;
    *range = *hit;
    return true;
  }

  // The match distance at a simulated point: the paper's at the front face,
  // growing with depth into the pallet (AcceptanceOptions).
  double Gate(const Eigen::Vector2d& simulated) const {
    const double depth = std::max(0.0, transform.InverseTransform(simulated).x() - model.min_x());
    return options.match_distance + options.match_distance_per_depth * depth;
  }

  void AddSimulated(const Eigen::Vector2d& point, bool matched) {
    result.simulated.push_back(point);
    result.simulated_matched.push_back(matched);
  }

  void CastBeam(int i);
  void CastFilteredBeam(int i, bool hits, double hit, int block);
  bool AtAFaceEnd(const Eigen::Vector2d& simulated, int segment, double hit) const;
  double Couple(int i, double hit, const Eigen::Vector2d& simulated);
};

// A beam whose return the point filter removed hit something that is not
// the pallet (vision says so). Nearer than the model, or where the model has
// nothing, it is evidence neither way. Beyond the model's face it is: the
// beam went through where the pose puts a block, whatever it met behind (the
// neighbour a pose straddling two pallets was fitted to).
void Caster::CastFilteredBeam(int i, bool hits, double hit, int block) {
  const BeamGeometry& g = scan.geometry;
  const bool inside_model_range = hits && hit >= g.range_min && hit <= g.range_max;
  if (inside_model_range) ++tally.reached_filtered[block];
  if (inside_model_range && !scan.removed_ranges.empty() &&
      scan.removed_ranges[i] > hit + options.match_distance) {
    ++result.simulated_points;
    ++result.see_through;
    ++tally.simulated[block];
    ++tally.see_through[block];
    AddSimulated(BeamPoint(i, hit), false);
  }
}

// Whether a simulated point lies within the allowance of its face's end: a
// face's end lies somewhere in the gap between two beams (the scanner samples
// bearings, it does not see edges), so the last simulated beam before it may
// pass the real block without the pose being wrong; real blocks may also be
// chamfered or worn (options.edge_shrink of a face, shared by its two ends).
// A beam there passing the block is no evidence that the block is not where
// the pose has it.
bool Caster::AtAFaceEnd(const Eigen::Vector2d& simulated, int segment, double hit) const {
  if (!options.excuse_face_ends) return false;
  const Segment2d& face = faces.segments[segment];
  const double allowance =
      0.5 * options.edge_shrink * face.Length() + hit * scan.geometry.angle_increment;
  return DistanceToNearerEnd(simulated, face) < allowance;
}

// Couples the simulated point of beam i with the nearest real point within
// kCouplingReach; returns that distance (infinity when none).
double Caster::Couple(int i, double hit, const Eigen::Vector2d& simulated) {
  const BeamGeometry& g = scan.geometry;
  const int reach = static_cast<int>(std::ceil(kCouplingReach / (hit * g.angle_increment))) + 1;
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector2d best_point = Eigen::Vector2d::Zero();
  for (int j = std::max(0, i - reach); j <= std::min(g.beam_count - 1, i + reach); ++j) {
    if (!scan.IsReturn(j)) continue;
    const Eigen::Vector2d real = BeamPoint(j, scan.ranges[j]);
    const double d = (real - simulated).norm();
    if (d < best) {
      best = d;
      best_point = real;
    }
  }
  if (best <= kCouplingReach) {
    tally.offset_sum += best_point - simulated;
    ++tally.coupled;
  }
  return best;
}

void Caster::CastBeam(int i) {
  const BeamGeometry& g = scan.geometry;
  double hit = 0.0;
  int segment = -1;
  const bool hits = FirstHit(i, &hit, &segment);
  const int block = hits ? faces.block[segment] : -1;
  if (scan.IsFiltered(i)) {
    CastFilteredBeam(i, hits, hit, block);
    return;
  }
  if (!hits || hit < g.range_min || hit > g.range_max) {
    // The beam passes through the pallet's openings: a real return inside
    // the footprint, away from every block, is something solid where the
    // fork pockets are (a wall or a crate face the pose was fitted to).
    if (scan.IsReturn(i) &&
        InOpening(model, transform.InverseTransform(BeamPoint(i, scan.ranges[i])),
                  options.match_distance)) {
      ++result.simulated_points;
      ++result.in_openings;
      AddSimulated(BeamPoint(i, scan.ranges[i]), false);
    }
    return;
  }
  ++tally.reached[block];
  // A beam whose real return is nearer than the model, from something
  // beside the pallet (a box shadowing a side face), shows a part of the
  // model that cannot be seen: no evidence either way. A nearer return from
  // within the pallet's width is evidence against the pose: inside the
  // footprint a real pallet is empty (its fork openings), and in front of
  // the face it would be the very thing the forks must not hit; a wall, a
  // box face or the real pallet's front row seen by a pose shifted back all
  // land there.
  if (scan.IsReturn(i) && scan.ranges[i] < hit - options.match_distance) {
    const Eigen::Vector2d q = transform.InverseTransform(BeamPoint(i, scan.ranges[i]));
    const double m = options.match_distance;
    if (q.y() <= model.min_y() - m || q.y() >= model.max_y() + m || OnAColumnBoard(model, q, m)) {
      ++result.occluded_points;
      return;
    }
  }
  const Eigen::Vector2d simulated = BeamPoint(i, hit);
  const double gate = Gate(simulated);
  const bool beyond = !scan.IsReturn(i) || scan.ranges[i] > hit + gate;
  const double best = Couple(i, hit, simulated);
  const bool matched = best <= gate;
  if (!matched && beyond && AtAFaceEnd(simulated, segment, hit)) {
    ++result.edge_points;
    return;
  }
  // A beam meeting a face at a grazing angle often returns nothing or
  // passes its chamfered edge on a real block: only beams within 60 deg of
  // the face's normal are evidence that the block is not there.
  // Behind the front row a block may stand as far from where the pose puts
  // it as the gate grows there: a beam passing within that of its face's
  // ends may pass beside the real block.
  const Segment2d& face = faces.segments[segment];
  const double beside = gate - options.match_distance;
  const bool passes = scan.IsReturn(i) && beyond && !matched &&
                      std::abs(direction(i).dot(face.normal)) >= kMinSeeThroughIncidence &&
                      DistanceToNearerEnd(simulated, face) > beside;
  ++result.simulated_points;
  ++tally.simulated[block];
  if (passes) {
    ++result.see_through;
    ++tally.see_through[block];
  }
  if (matched) {
    ++result.matched_points;
    ++result.matched_per_block[block];
  }
  AddSimulated(simulated, matched);
}

// Beams passing through where the pose puts a block count against it only
// where they are most of that block's beams: the block is then not where the
// pose has it (a pose straddling a gap, a wall seen through an opening). A
// real block narrower than drawn lets some edge beams pass and is still
// there. A block behind the front row that the beams mostly pass through may
// be missing or displaced on this pallet (broken, repaired, a non-EPAL
// copy): it leaves the tally, for at most a third of those blocks and one
// per row. The front row, which the forks meet, is never excused.
void ExcuseMissingBlocks(const PalletModel& model, const std::vector<BlockRow>& rows,
                         const Tally& tally, AcceptanceResult* result) {
  std::vector<bool> front(model.blocks().size(), false);
  for (const int b : rows.front().blocks) front[b] = true;
  const int behind = static_cast<int>(model.blocks().size() - rows.front().blocks.size());
  std::vector<std::pair<double, int>> absent;  // (share passed through, block)
  int passed_through = 0;
  for (size_t b = 0; b < model.blocks().size(); ++b) {
    if (tally.simulated[b] == 0 || tally.see_through[b] < 0.5 * tally.simulated[b]) continue;
    if (front[b] || tally.simulated[b] < kMinPointsPerSeenBlock) {
      passed_through += tally.see_through[b];
    } else {
      absent.push_back(
          {static_cast<double>(tally.see_through[b]) / tally.simulated[b], static_cast<int>(b)});
    }
  }
  std::sort(absent.rbegin(), absent.rend());
  std::vector<int> row_of(model.blocks().size(), 0);
  for (size_t r = 0; r < rows.size(); ++r)
    for (const int b : rows[r].blocks) row_of[b] = static_cast<int>(r);
  std::vector<bool> row_excused(rows.size(), false);
  for (const auto& [share, b] : absent) {
    if (static_cast<int>(result->missing_blocks.size()) >= behind / 3 || row_excused[row_of[b]]) {
      passed_through += tally.see_through[b];
      continue;
    }
    row_excused[row_of[b]] = true;
    result->missing_blocks.push_back(b);
    result->simulated_points -= tally.simulated[b];
    result->matched_points -= result->matched_per_block[b];
    result->matched_per_block[b] = 0;
  }
  result->see_through = passed_through;
}

// Every row the pose shows must be there: a wall, a rack or a box front
// matches one or two rows of a pallet's pattern, a real pallet shows the rows
// behind its front through the fork openings as well. The first row in view
// with no matched block, or -1.
int MissingRow(const std::vector<BlockRow>& rows, const Tally& tally,
               const AcceptanceResult& result) {
  for (size_t r = 0; r < rows.size(); ++r) {
    // Counted over the row, not per block: from 4 m on a row behind the front
    // is reached by a beam or two per block through the fork openings, and a
    // dropout of one of them is no missing row.
    int simulated = 0, matched = 0;
    for (const int b : rows[r].blocks) {
      // An excused block was in view too: a row of excused and unmatched
      // blocks is a row that is not there.
      simulated += tally.simulated[b];
      if (std::find(result.missing_blocks.begin(), result.missing_blocks.end(), b) !=
          result.missing_blocks.end())
        continue;
      matched += result.matched_per_block[b];
    }
    if (simulated >= kMinPointsPerSeenBlock && matched < kMinPointsPerSeenBlock)
      return static_cast<int>(r);
  }
  return -1;
}

// The angle (degrees) between the front face's outward normal and the
// direction from its centre to the sensor; for a half-turn symmetric model
// the nearer of its two fronts.
double FrontFaceIncidence(const PalletModel& model, const Pose2d& pose) {
  const Pose2d front = model.CanonicalPose(pose);
  const Eigen::Vector2d centre =
      front.Transform({model.min_x(), 0.5 * (model.min_y() + model.max_y())});
  const Eigen::Vector2d outward(-std::cos(front.theta), -std::sin(front.theta));
  if (centre.norm() == 0.0) return 0.0;
  const double c = std::clamp(outward.dot(-centre) / centre.norm(), -1.0, 1.0);
  return std::acos(c) * 180.0 / kPi;
}

// The row of blocks facing the sensor: the front row, or for a half-turn
// symmetric model seen from behind the back row.
const BlockRow& RowFacingSensor(const PalletModel& model, const Pose2d& pose,
                                const std::vector<BlockRow>& rows) {
  const Pose2d canonical = model.CanonicalPose(pose);
  const bool seen_from_behind = canonical.x != pose.x || canonical.y != pose.y;
  return seen_from_behind ? rows.back() : rows.front();
}

// The first block of the row facing the sensor that the beams reach but
// that matched nothing, or -1 (AcceptanceOptions::whole_front_row). With
// `count_hidden` a block hidden behind nearer returns counts as reached
// (AcceptanceOptions::front_row_unhidden).
int UnmatchedFrontBlock(const PalletModel& model, const Pose2d& pose,
                        const std::vector<BlockRow>& rows, const Tally& tally,
                        const AcceptanceResult& result, bool count_hidden) {
  for (const int b : RowFacingSensor(model, pose, rows).blocks) {
    // One stray beam on a block's corner is not "in view".
    const int in_view = count_hidden ? tally.reached[b] : tally.simulated[b];
    if (in_view > kMinPointsPerSeenBlock && result.matched_per_block[b] < kMinPointsPerSeenBlock)
      return b;
  }
  return -1;
}

// The first block of the row facing the sensor whose centre lies outside
// the scanner's field of view or beyond its range, or -1: such a block can
// neither be confirmed nor ruled out, and a pose that puts most of a pallet
// where the scanner cannot see matches one column of blocks along anything
// straight.
int FrontBlockOutOfView(const PalletModel& model, const Pose2d& pose,
                        const std::vector<BlockRow>& rows, const BeamGeometry& g) {
  const double span = g.angle_increment * (g.beam_count - 1);
  for (const int b : RowFacingSensor(model, pose, rows).blocks) {
    const PalletBlock& block = model.blocks()[b];
    const Eigen::Vector2d c = pose.Transform({block.x, block.y});
    if (c.norm() > g.range_max) return b;
    if (span >= 2.0 * kPi - g.angle_increment) continue;  // an all-round scanner
    const double from_first = std::remainder(std::atan2(c.y(), c.x()) - g.angle_min, 2.0 * kPi);
    const double bearing = from_first < -g.angle_increment ? from_first + 2.0 * kPi : from_first;
    if (bearing < 0.0 || bearing > span) return b;
  }
  return -1;
}

// The blocks behind the row facing the sensor: how many matched, and how
// many beams the model's own geometry lets reach them (hidden behind nearer
// returns or not).
struct BehindFront {
  int matched_points = 0;
  int beams_reaching = 0;
};

BehindFront BlocksSeenBehindFront(const PalletModel& model, const Pose2d& pose,
                                  const std::vector<BlockRow>& rows, const Tally& tally,
                                  const AcceptanceResult& result) {
  const std::vector<int>& front = RowFacingSensor(model, pose, rows).blocks;
  BehindFront behind;
  for (size_t b = 0; b < result.matched_per_block.size(); ++b) {
    if (std::find(front.begin(), front.end(), static_cast<int>(b)) != front.end()) continue;
    behind.beams_reaching += tally.reached[b] + tally.reached_filtered[b];
    behind.matched_points += result.matched_per_block[b];
  }
  return behind;
}

// The corridor before the model's front face (core/planning/approach_corridor.h).
StatusOr<ApproachCorridor> CorridorOf(const PalletModel& model, const AcceptanceOptions& options) {
  DockingGoalOptions docking;
  docking.standoff = options.approach_standoff;
  docking.final_approach_length = std::max(0.0, options.approach_depth - options.approach_standoff);
  return ComputeApproachCorridor(model.Width(), TruckDimensions{options.approach_width}, docking);
}

// The widest object among the returns in the corridor the truck sweeps
// entering the face (AcceptanceOptions::approach_depth, approach_width: as
// wide as the truck or the fork openings, whichever is wider, centred on
// the face, from the face out), or nothing. An object is a run of neighbouring
// beams whose points lie within kObstacleGap of each other; it counts when
// one of its points stands kFaceMargin or more out, and it is measured whole
// from kObjectMargin out: a real object 8-12 cm before a real pallet's fork
// opening, jagged along the beams, had only three of its five returns past
// the face margin, 6 cm apart, and was taken for noise. Its size is the
// largest distance between two of its points.
std::optional<ApproachObstruction> WidestApproachObstacle(const PalletModel& model,
                                                          const Pose2d& pose,
                                                          const AveragedScan& scan,
                                                          BeamDirections& direction,
                                                          const AcceptanceOptions& options) {
  // Returns this close to the face may be its own (range noise, chipped
  // fronts): no object is seen from them alone.
  constexpr double kFaceMargin = 0.08;
  // Nearer than this the face's own scatter begins; an object's returns
  // between here and kFaceMargin are part of it.
  constexpr double kObjectMargin = 0.04;
  constexpr double kObstacleGap = 0.05;
  if (options.approach_depth <= 0.0) return std::nullopt;
  const std::optional<ForkOpenings> openings = ForkOpeningsOf(model);
  if (!openings) return std::nullopt;
  const double centre_y = 0.5 * (model.min_y() + model.max_y());
  const StatusOr<ApproachCorridor> corridor = CorridorOf(model, options);
  if (!corridor.ok()) return std::nullopt;
  // In the canonical pose the front row faces the sensor.
  const Pose2d front = model.CanonicalPose(pose);
  const BeamGeometry& g = scan.geometry;
  std::optional<ApproachObstruction> widest;
  std::vector<Eigen::Vector2d> run;
  std::vector<double> run_lateral;
  bool past_margin = false;
  double nearest = 0.0;
  int last_beam = -10;
  auto close_run = [&] {
    if (past_margin) {
      double extent = 0.0;
      for (size_t a = 0; a < run.size(); ++a)
        for (size_t b = a + 1; b < run.size(); ++b)
          extent = std::max(extent, (run[a] - run[b]).norm());
      // The object's edges lie somewhere in the gaps beyond its outer
      // beams: half a gap at each end.
      const double width = extent + run.back().norm() * g.angle_increment;
      const auto [lo, hi] = std::minmax_element(run_lateral.begin(), run_lateral.end());
      if (!widest || width > widest->width)
        widest = ApproachObstruction{nearest, width, 0.5 * (*lo + *hi) - centre_y};
    }
    run.clear();
    run_lateral.clear();
    past_margin = false;
    nearest = options.approach_depth;
  };
  for (int i = 0; i < g.beam_count; ++i) {
    // A return the colour filter took away still stands in the way: the
    // filter keeps the pallet's points for the fit, it does not clear the
    // approach (with the camera, 38 of 40 blocked simulated scenes were
    // otherwise accepted, the obstacle's returns removed as not pallet-coloured).
    const bool removed = scan.IsFiltered(i) && std::isfinite(scan.removed_ranges[i]);
    if (!scan.IsReturn(i) && !removed) continue;
    const double range = removed ? scan.removed_ranges[i] : scan.ranges[i];
    const Eigen::Vector2d p = range * direction(i);
    const Eigen::Vector2d q = front.InverseTransform(p);
    const double out = model.min_x() - q.x();
    if (out < kObjectMargin || !corridor->Contains({-out, q.y() - centre_y})) continue;
    if (i - last_beam > 2 || (!run.empty() && (p - run.back()).norm() > kObstacleGap)) close_run();
    run.push_back(p);
    run_lateral.push_back(q.y());
    last_beam = i;
    if (out >= kFaceMargin) {
      past_margin = true;
      nearest = std::min(nearest, out);
    }
  }
  close_run();
  return widest;
}

// The verdict on the counts: kNone when accepted, else why not.
Rejection Verdict(const PalletModel& model, const Pose2d& pose, const AveragedScan& scan,
                  BeamDirections& direction, const std::vector<BlockRow>& rows, const Tally& tally,
                  const AcceptanceResult& result, const AcceptanceOptions& options) {
  const int blocks_needed =
      std::min<int>(options.min_blocks_seen, static_cast<int>(model.blocks().size()));
  if (options.whole_front_row) {
    if (const int b = UnmatchedFrontBlock(model, pose, rows, tally, result, false); b >= 0)
      return {RejectionCode::kEntryBlockUnmatched,
              "block " + std::to_string(b) +
                  " of the front row is in view but matched nothing: a pallet's front row "
                  "shows every block the beams reach"};
  }
  // Far off and obliquely a pallet's own front row hides the rows behind it
  // (the fork openings then pass a beam or two): the rule holds where the
  // model's geometry lets the beams reach them.
  if (rows.size() > 1) {
    if (const BehindFront behind = BlocksSeenBehindFront(model, pose, rows, tally, result);
        behind.beams_reaching > kMinPointsPerSeenBlock &&
        behind.matched_points < kMinPointsPerSeenBlock * options.min_blocks_behind_front)
      return {RejectionCode::kNothingBehindFront,
              std::to_string(behind.matched_points) +
                  " simulated points behind the front row matched (need " +
                  std::to_string(kMinPointsPerSeenBlock * options.min_blocks_behind_front) +
                  "): a row of blocks with nothing behind it is not a pallet"};
  }
  if (const int missing_row = MissingRow(rows, tally, result); missing_row >= 0) {
    return {RejectionCode::kRowMissing,
            "row " + std::to_string(missing_row) +
                " of the model's block rows would be in view but none of its blocks matched"};
  }
  if (result.blocks_seen < blocks_needed) {
    return {RejectionCode::kTooFewBlocks,
            "only " + std::to_string(result.blocks_seen) + " of the model's blocks matched (need " +
                std::to_string(blocks_needed) + "): one flat face is not a pallet"};
  }
  if (result.simulated_points < options.min_visible_points ||
      result.simulated_points <
          options.min_unoccluded_ratio * (result.simulated_points + result.occluded_points)) {
    return {RejectionCode::kTooFewVisiblePoints,
            "only " + std::to_string(result.simulated_points) +
                " model points would be visible at the pose (" +
                std::to_string(result.occluded_points) + " hidden behind nearer returns; need " +
                std::to_string(options.min_visible_points) + " and enough of it unhidden)"};
  }
  if (result.match_ratio < options.min_match_ratio) {
    char buffer[200];
    std::snprintf(buffer, sizeof(buffer),
                  "match ratio %.2f below %.2f (%d of %d simulated points within %.3f m, "
                  "+%.3f m per m of depth)",
                  result.match_ratio, options.min_match_ratio, result.matched_points,
                  result.simulated_points, options.match_distance,
                  options.match_distance_per_depth);
    return {RejectionCode::kLowMatchRatio, buffer};
  }
  if (result.see_through >
      options.max_see_through_ratio * static_cast<double>(result.simulated_points)) {
    return {RejectionCode::kSeeThrough,
            std::to_string(result.see_through) + " beams pass through where the model has a block"};
  }
  // The pallet's shape passed: now whether its face can be entered (the
  // verdict then says a pallet is there, docs/method.md "Verdicts").
  if (const double incidence = FrontFaceIncidence(model, pose);
      incidence > options.max_front_incidence_deg) {
    char buffer[200];
    std::snprintf(buffer, sizeof(buffer),
                  "the front face would be seen %.0f deg from its normal (at most %.0f): the "
                  "face the forks enter is not in view",
                  incidence, options.max_front_incidence_deg);
    return {RejectionCode::kEntryFaceNotInView, buffer};
  }
  if (options.whole_front_row && options.front_row_unhidden) {
    if (const int b = FrontBlockOutOfView(model, pose, rows, scan.geometry); b >= 0)
      return {RejectionCode::kEntryFaceOutOfView,
              "block " + std::to_string(b) +
                  " of the front row is outside the scanner's field of view: the face the "
                  "forks enter must be seen whole"};
    if (const int b = UnmatchedFrontBlock(model, pose, rows, tally, result, true); b >= 0)
      return {RejectionCode::kEntryFaceHidden,
              "block " + std::to_string(b) +
                  " of the front row is hidden behind nearer returns: the face the forks "
                  "enter must be seen whole"};
  }
  if (result.obstruction && result.obstruction->width > options.max_approach_obstacle) {
    char buffer[240];
    std::snprintf(buffer, sizeof(buffer),
                  "an obstacle %.2f m wide stands %.2f m in front of the face the forks enter, "
                  "%.2f m off its centre, in the corridor the truck sweeps entering it: blocked",
                  result.obstruction->width, result.obstruction->distance,
                  result.obstruction->lateral);
    return {RejectionCode::kApproachBlocked, buffer};
  }
  return {};
}

}  // namespace

AcceptanceResult TestAcceptance(const PalletModel& model, const Pose2d& pose,
                                const AveragedScan& scan, const AcceptanceOptions& options) {
  AcceptanceResult result;
  const BeamGeometry& g = scan.geometry;
  const VisibleFaces faces = FacesTowardsSensor(model, pose);
  result.matched_per_block.assign(model.blocks().size(), 0);
  Tally tally(model.blocks().size());
  BeamDirections direction(g);
  const PoseTransform transform(pose);
  Caster caster{model, pose, transform, scan, options, faces, direction, result, tally};

  // Only beams whose bearing falls within the model's angular extent can hit it.
  const BearingWindow window = ModelBearings(model, pose);
  for (int i = 0; i < g.beam_count; ++i) {
    const double rel = AngleDifference(g.BeamAngle(i), window.centre);
    if (rel < window.lo - g.angle_increment || rel > window.hi + g.angle_increment) continue;
    caster.CastBeam(i);
  }
  if (tally.coupled > 0) result.centroid_offset = tally.offset_sum / tally.coupled;

  const std::vector<BlockRow> rows = BlockRows(model);
  ExcuseMissingBlocks(model, rows, tally, &result);
  if (result.simulated_points > 0)
    result.match_ratio = static_cast<double>(result.matched_points) / result.simulated_points;
  for (const int matched : result.matched_per_block)
    if (matched >= kMinPointsPerSeenBlock) ++result.blocks_seen;
  result.obstruction = WidestApproachObstacle(model, pose, scan, direction, options);
  Rejection rejection = Verdict(model, pose, scan, direction, rows, tally, result, options);
  result.code = rejection.code;
  result.reason = std::move(rejection.message);
  result.accepted = result.code == RejectionCode::kNone;
  return result;
}

}  // namespace palletdock
