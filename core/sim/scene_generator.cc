#include "core/sim/scene_generator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "core/common/option_checks.h"
#include "core/common/random.h"
#include "core/model/builtin_models.h"
#include "core/model/fork_openings.h"
#include "core/model/model_deviation.h"

namespace palletdock {
namespace {

// Draws per object and per whole scene before the options are declared too
// tight to place anything in.
constexpr int kPlacementTries = 200;
constexpr int kSceneTries = 50;
// Nothing stands this close to the scanner: a truck's own bumper zone.
constexpr double kSensorClearance = 0.3;
// Clearance of obstacles from the rays between sensor and front face: beam
// footprints are about a centimetre wide at these ranges, so an object
// grazing the line of sight would already cut the front face's beams.
constexpr double kLineOfSightClearance = 0.02;
// Obstacles do not touch each other, so each stays a separate solid.
constexpr double kObstacleSpacing = 0.02;
// Boxes: "block-sized" ones mimic a pallet block (the paper's case B: "shape and
// dimension similar to that of the pallet slats"); others are cartons and crates.
constexpr double kBlockBoxMin = 0.08, kBlockBoxMax = 0.18;
constexpr double kCrateMin = 0.20, kCrateMax = 0.80;
// Empty scenes: clutter inside the would-be pallet's footprint grown by this,
// wall pieces this long.
constexpr double kClutterMargin = 0.30;
constexpr double kWallPieceMin = 0.30, kWallPieceMax = 1.50;
constexpr double kInfinity = std::numeric_limits<double>::infinity();

double Cross(const Eigen::Vector2d& u, const Eigen::Vector2d& v) {
  return u.x() * v.y() - u.y() * v.x();
}

// A convex solid for placement checks: a counter-clockwise polygon, a
// segment (two vertices) or a circle (no vertices).
struct Solid {
  std::vector<Eigen::Vector2d> vertices;
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double radius = 0.0;

  bool IsCircle() const { return vertices.empty(); }
  bool IsPolygon() const { return vertices.size() >= 3; }
};

Solid Polygon(std::vector<Eigen::Vector2d> vertices) {
  double area = 0.0;
  for (size_t i = 0; i < vertices.size(); ++i)
    area += Cross(vertices[i], vertices[(i + 1) % vertices.size()]);
  if (area < 0.0) std::reverse(vertices.begin(), vertices.end());
  return {std::move(vertices), Eigen::Vector2d::Zero(), 0.0};
}

Solid Circle(const Eigen::Vector2d& center, double radius) { return {{}, center, radius}; }

Solid Segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return {{a, b}, Eigen::Vector2d::Zero(), 0.0};
}

// The approach corridor before the entry face at `entry_pose`, as solids:
// what ApproachCorridor's rectangles cover in the LIDAR frame.
std::vector<Solid> CorridorSolids(const ApproachCorridor& corridor, const Pose2d& entry_pose) {
  std::vector<Solid> solids;
  for (const CorridorRectangle* r : {&corridor.near, &corridor.far}) {
    if (!(r->min_x < r->max_x)) continue;
    const auto corners = r->CornersAt(entry_pose);
    solids.push_back(Polygon({corners.begin(), corners.end()}));
  }
  return solids;
}

// The entry pose of `face` of a pallet at `pose`: the model's entry frame
// composed with the pose, for a symmetric model the nearer to the sensor of
// its two faces of that kind.
Pose2d CanonicalEntryPose(const PalletModel& model, const Pose2d& pose, EntryFace face) {
  const Pose2d frame = model.EntryFrame(face);
  const Pose2d here = Compose(pose, frame);
  if (!model.symmetric_half_turn()) return here;
  const Pose2d other = Compose(model.EquivalentPose(pose), frame);
  return other.Translation().norm() < here.Translation().norm() ? other : here;
}

// The pallet's footprint: the bounding rectangle of its blocks, gaps
// included, since nothing may stand between the blocks either.
Solid Footprint(const PalletModel& model, const Pose2d& pose) {
  return Polygon({pose.Transform({model.min_x(), model.min_y()}),
                  pose.Transform({model.max_x(), model.min_y()}),
                  pose.Transform({model.max_x(), model.max_y()}),
                  pose.Transform({model.min_x(), model.max_y()})});
}

// The triangle swept by the rays from the sensor to the pallet's front face.
Solid LineOfSight(const PalletModel& model, const Pose2d& pose) {
  return Polygon({Eigen::Vector2d::Zero(), pose.Transform({model.min_x(), model.min_y()}),
                  pose.Transform({model.min_x(), model.max_y()})});
}

std::vector<Segment2d> Edges(const Solid& s) {
  std::vector<Segment2d> edges;
  if (s.vertices.size() == 2) {
    edges.push_back({s.vertices[0], s.vertices[1], Eigen::Vector2d::Zero()});
  } else {
    for (size_t i = 0; i < s.vertices.size(); ++i)
      edges.push_back(
          {s.vertices[i], s.vertices[(i + 1) % s.vertices.size()], Eigen::Vector2d::Zero()});
  }
  return edges;
}

bool Contains(const Solid& polygon, const Eigen::Vector2d& p) {
  if (!polygon.IsPolygon()) return false;
  const auto& v = polygon.vertices;
  for (size_t i = 0; i < v.size(); ++i) {
    if (Cross(v[(i + 1) % v.size()] - v[i], p - v[i]) < 0.0) return false;
  }
  return true;
}

bool SegmentsCross(const Segment2d& s, const Segment2d& t) {
  const double d1 = Cross(s.b - s.a, t.a - s.a), d2 = Cross(s.b - s.a, t.b - s.a);
  const double d3 = Cross(t.b - t.a, s.a - t.a), d4 = Cross(t.b - t.a, s.b - t.a);
  return ((d1 > 0.0) != (d2 > 0.0)) && ((d3 > 0.0) != (d4 > 0.0));
}

double SegmentDistance(const Segment2d& s, const Segment2d& t) {
  if (SegmentsCross(s, t)) return 0.0;
  return std::min({DistanceToSegment(s.a, t), DistanceToSegment(s.b, t), DistanceToSegment(t.a, s),
                   DistanceToSegment(t.b, s)});
}

// Distance between the solids' boundaries, 0 when they touch or overlap.
double Distance(const Solid& a, const Solid& b) {
  for (const Solid* inner : {&a, &b}) {
    const Solid& outer = inner == &a ? b : a;
    if (inner->IsCircle() && Contains(outer, inner->center)) return 0.0;
    for (const Eigen::Vector2d& v : inner->vertices) {
      if (Contains(outer, v)) return 0.0;
    }
  }
  if (a.IsCircle() && b.IsCircle())
    return std::max(0.0, (a.center - b.center).norm() - a.radius - b.radius);
  double best = kInfinity;
  if (a.IsCircle() || b.IsCircle()) {
    const Solid& circle = a.IsCircle() ? a : b;
    const Solid& other = a.IsCircle() ? b : a;
    for (const Segment2d& e : Edges(other))
      best = std::min(best, DistanceToSegment(circle.center, e) - circle.radius);
    return std::max(0.0, best);
  }
  for (const Segment2d& e : Edges(a)) {
    for (const Segment2d& f : Edges(b)) best = std::min(best, SegmentDistance(e, f));
  }
  return best;
}

Solid BoxSolid(const SceneBox& box) { return Polygon(box.Corners()); }

// What an obstacle must keep clear of.
struct Placement {
  std::vector<Solid> footprints;      // pallets
  std::vector<Solid> lines_of_sight;  // sensor to each pallet's front face
  std::vector<Solid> obstacles;       // placed so far

  bool Fits(const Solid& s) const {
    if (Distance(s, Circle(Eigen::Vector2d::Zero(), kSensorClearance)) <= 0.0) return false;
    for (const Solid& f : footprints) {
      if (Distance(s, f) <= 0.0) return false;
    }
    for (const Solid& l : lines_of_sight) {
      if (Distance(s, l) < kLineOfSightClearance) return false;
    }
    for (const Solid& o : obstacles) {
      if (Distance(s, o) < kObstacleSpacing) return false;
    }
    return true;
  }
};

// True when `p` lies within the scanner's field of view and range.
bool InFieldOfView(const Eigen::Vector2d& p, const ScannerSpec& scanner) {
  const BeamGeometry& beams = scanner.beams;
  const double span = beams.angle_increment * (beams.beam_count - 1);
  if (p.norm() >= beams.range_max) return false;
  double offset = NormalizeAngle(std::atan2(p.y(), p.x()) - beams.angle_min);
  if (offset < 0.0) offset += 2.0 * kPi;
  return offset <= span;
}

// True when every corner of the footprint is inside the scanner's field of
// view and range, and the sensor is clear of it.
bool InView(const PalletModel& model, const Pose2d& pose, const ScannerSpec& scanner) {
  const Solid footprint = Footprint(model, pose);
  if (Distance(footprint, Circle(Eigen::Vector2d::Zero(), kSensorClearance)) <= 0.0) return false;
  for (const Eigen::Vector2d& corner : footprint.vertices) {
    if (!InFieldOfView(corner, scanner)) return false;
  }
  return true;
}

class Generator {
 public:
  // `short_corridor` is the approach corridor before the model's short face.
  Generator(const SceneGeneratorOptions& options, const PalletModel& model,
            const ApproachCorridor& short_corridor, std::uint64_t seed)
      : options_(options), model_(model), corridor_(short_corridor), rng_(Rng::Derive(seed, 0)) {}

  std::optional<GeneratedScene> TryGenerate(SceneKind kind) {
    GeneratedScene out;
    out.kind = kind;
    out.search = options_.search;
    placement_ = Placement();

    const auto pose = SamplePalletPose(kind);
    if (!pose) return std::nullopt;
    switch (kind) {
      case SceneKind::kSideOn:
      case SceneKind::kLongSide:
      case SceneKind::kClosedSide:
        // Along its side: a four-way pallet is entered there, a two-way
        // pallet shows no entry face.
        out.pallets.push_back(*pose);
        out.scene.pallets.push_back({model_, *pose});
        if (model_.HasEntryFace(EntryFace::kLong)) {
          SetEntry(&out, *pose, EntryFace::kLong, LocalizeVerdict::kPickable);
        } else {
          out.verdict = LocalizeVerdict::kNoEntryInView;
        }
        SetPrior(&out);
        return out;
      case SceneKind::kBlocked:
        // A pallet, but the forks cannot enter it.
        out.pallets.push_back(*pose);
        out.scene.pallets.push_back({model_, *pose});
        SetEntry(&out, *pose, EntryFace::kShort, LocalizeVerdict::kBlocked);
        if (!BlockOpenings(*pose, &out.scene)) return std::nullopt;
        SetPrior(&out);
        return out;
      case SceneKind::kCorridorBlocked:
      case SceneKind::kCorridorClear: {
        const bool blocked = kind == SceneKind::kCorridorBlocked;
        out.pallets.push_back(*pose);
        out.scene.pallets.push_back({model_, *pose});
        SetEntry(&out, *pose, EntryFace::kShort,
                 blocked ? LocalizeVerdict::kBlocked : LocalizeVerdict::kPickable);
        if (!blocked) out.target = *pose;
        if (!AddCorridorObstacle(*pose, blocked, &out.scene)) return std::nullopt;
        SetPrior(&out);
        return out;
      }
      case SceneKind::kEmpty:
        out.verdict = LocalizeVerdict::kNothingFound;
        if (!AddClutter(*pose, &out.scene)) return std::nullopt;
        if (options_.give_prior) out.prior = SamplePrior(*pose);
        return out;
      default:
        break;
    }

    out.target = *pose;
    out.pallets.push_back(*pose);
    SetEntry(&out, *pose, EntryFace::kShort, LocalizeVerdict::kPickable);
    if (kind == SceneKind::kWorn) {
      const std::optional<PalletModel> worn = Worn(model_);
      if (!worn) return std::nullopt;
      out.scene.pallets.push_back({*worn, *pose});
      if (rng_.Bernoulli(options_.wear.column_board_probability))
        AddColumnBoards(*worn, *pose, &out.scene);
    } else {
      out.scene.pallets.push_back({model_, *pose});
    }
    placement_.footprints.push_back(Footprint(model_, *pose));
    for (Solid& s : CorridorSolids(corridor_, *pose)) placement_.footprints.push_back(std::move(s));
    placement_.lines_of_sight.push_back(LineOfSight(model_, *pose));

    switch (kind) {
      case SceneKind::kBoxes: {
        const int count = 1 + static_cast<int>(rng_.UniformIndex(3));
        for (int i = 0; i < count; ++i) {
          if (!AddBox(*pose, &out.scene)) return std::nullopt;
        }
        break;
      }
      case SceneKind::kFlushBoxes: {
        const int count = 1 + static_cast<int>(rng_.UniformIndex(3));
        for (int i = 0; i < count; ++i) {
          if (!AddFlushBox(*pose, &out.scene)) return std::nullopt;
        }
        break;
      }
      case SceneKind::kPipes: {
        const int count = 1 + static_cast<int>(rng_.UniformIndex(4));
        for (int i = 0; i < count; ++i) {
          if (!AddPipe(*pose, &out.scene)) return std::nullopt;
        }
        break;
      }
      case SceneKind::kWall:
        if (!AddWall(*pose, &out.scene)) return std::nullopt;
        break;
      case SceneKind::kAdjacent: {
        const auto other = AddAdjacentPallet(*pose, &out.scene);
        if (!other) return std::nullopt;
        out.pallets.push_back(*other);
        if (options_.give_prior) {
          out.prior = SamplePriorNearer(*pose, *other);
          if (!out.prior) return std::nullopt;
        }
        return out;
      }
      default:
        break;
    }
    SetPrior(&out);
    return out;
  }

 private:
  void SetEntry(GeneratedScene* out, const Pose2d& pose, EntryFace face,
                LocalizeVerdict verdict) const {
    out->verdict = verdict;
    out->entry_face = face;
    out->entry_pose = CanonicalEntryPose(model_, pose, face);
  }

  // The prior about the pose a localizer reports: the entry pose, or the
  // pallet's when no entry face is in view.
  void SetPrior(GeneratedScene* out) {
    if (!options_.give_prior) return;
    out->prior = SamplePrior(out->entry_pose ? *out->entry_pose : out->pallets.front());
  }

  // Corridor scenes: one pipe or box before the short face of the pallet at
  // `pallet`, wholly between options.corridor_min_distance and the
  // corridor's end; `in_corridor`: across it within the truck's width, else
  // beside it (SceneGeneratorOptions::corridor_clear_margin). It keeps
  // clear of the sensor and the pallet, stands in the field of view and
  // leaves the pallet recognisable (see `beams`).
  bool AddCorridorObstacle(const Pose2d& pallet, bool in_corridor, Scene* scene) {
    constexpr double kBoxMax = 0.40;
    const Pose2d entry = CanonicalEntryPose(model_, pallet, EntryFace::kShort);
    const double near_end = options_.corridor_min_distance;
    const double far_end = corridor_.Depth();
    const double half_width = corridor_.far.half_width;
    // The beams it must leave free: in the corridor those to each front
    // block's face (it stands before the openings), beside it those to the
    // whole face, as in every scene whose pallet is to be picked.
    std::vector<Solid> beams;
    if (in_corridor) {
      const PalletModel view = model_.FaceView(EntryFace::kShort);
      const std::vector<BlockRow> rows = BlockRows(view);
      if (rows.empty()) return false;
      for (const int i : rows.front().blocks) {
        const PalletBlock& b = view.blocks()[i];
        const double x = b.x - 0.5 * b.depth;
        beams.push_back(Polygon({Eigen::Vector2d::Zero(), entry.Transform({x, b.y - 0.5 * b.width}),
                                 entry.Transform({x, b.y + 0.5 * b.width})}));
      }
    } else {
      beams.push_back(LineOfSight(model_, pallet));
    }
    const Solid footprint = Footprint(model_, pallet);
    for (int attempt = 0; attempt < kPlacementTries; ++attempt) {
      const bool pipe = rng_.Bernoulli(0.5);
      // Its shape and its half extents along and across the entry frame.
      SceneBox box;
      double radius = 0.0, half_x = 0.0, half_y = 0.0;
      if (pipe) {
        radius = rng_.Uniform(options_.pipe_min_radius, options_.pipe_max_radius);
        half_x = half_y = radius;
      } else {
        box.size_x = rng_.Uniform(kBlockBoxMin, kBoxMax);
        box.size_y = rng_.Uniform(kBlockBoxMin, kBoxMax);
        box.pose.theta = rng_.Uniform(-0.3, 0.3);
        const double c = std::abs(std::cos(box.pose.theta)), s = std::abs(std::sin(box.pose.theta));
        half_x = 0.5 * (box.size_x * c + box.size_y * s);
        half_y = 0.5 * (box.size_x * s + box.size_y * c);
      }
      if (far_end - near_end < 2.0 * half_x) continue;
      const double out = rng_.Uniform(near_end + half_x, far_end - half_x);
      double across = 0.0;
      if (in_corridor) {
        if (half_width < half_y) continue;
        across = rng_.Uniform(-half_width + half_y, half_width - half_y);
      } else {
        const double side = rng_.Bernoulli(0.5) ? 1.0 : -1.0;
        const double offset =
            rng_.Uniform(options_.corridor_clear_margin,
                         options_.corridor_clear_margin + options_.corridor_clear_max_offset);
        across = side * (half_width + offset + half_y);
      }
      Solid solid;
      if (pipe) {
        solid = Circle(entry.Transform({-out, across}), radius);
      } else {
        box.pose = Compose(entry, Pose2d{-out, across, box.pose.theta});
        solid = BoxSolid(box);
      }
      const Eigen::Vector2d centre = entry.Transform({-out, across});
      if (!InFieldOfView(centre, options_.scanner)) continue;
      if (Distance(solid, Circle(Eigen::Vector2d::Zero(), kSensorClearance)) <= 0.0) continue;
      if (Distance(solid, footprint) <= 0.0) continue;
      bool shadows = false;
      for (const Solid& b : beams) shadows = shadows || Distance(solid, b) < kLineOfSightClearance;
      if (shadows) continue;
      if (pipe) {
        scene->pipes.push_back({solid.center, radius});
      } else {
        scene->boxes.push_back(box);
      }
      return true;
    }
    return false;
  }

  // Boards joining the blocks of each outer column, from one block's back to
  // the next one's front, on the blocks' centre line.
  static void AddColumnBoards(const PalletModel& model, const Pose2d& pose, Scene* scene) {
    const double outer = std::max(std::abs(model.min_y()), std::abs(model.max_y()));
    for (const double side : {-1.0, 1.0}) {
      std::vector<PalletBlock> column;
      for (const PalletBlock& b : model.blocks())
        if (side * b.y > 0.0 && side * b.y + 0.5 * b.width > outer - 0.5 * b.width)
          column.push_back(b);
      std::sort(column.begin(), column.end(),
                [](const PalletBlock& a, const PalletBlock& b) { return a.x < b.x; });
      for (size_t k = 1; k < column.size(); ++k) {
        const PalletBlock& a = column[k - 1];
        const PalletBlock& b = column[k];
        scene->walls.push_back({pose.Transform({a.x + 0.5 * a.depth, a.y}),
                                pose.Transform({b.x - 0.5 * b.depth, b.y})});
      }
    }
  }

  // `model` as a real pallet of its type may be (SceneGeneratorOptions::wear):
  // the front face stays at x = 0, so the scene's true pose is the model's.
  std::optional<PalletModel> Worn(const PalletModel& model) {
    const PalletWear& w = options_.wear;
    const std::vector<BlockRow> rows = BlockRows(model);
    std::vector<PalletBlock> blocks = model.blocks();
    const double scale = rng_.Uniform(w.min_width_scale, w.max_width_scale);
    std::vector<bool> keep(blocks.size(), true);
    if (rows.size() > 1 && rng_.Bernoulli(w.missing_block_probability)) {
      const BlockRow& row = rows[1 + rng_.UniformIndex(rows.size() - 1)];
      keep[row.blocks[rng_.UniformIndex(row.blocks.size())]] = false;
    }
    for (size_t r = 0; r < rows.size(); ++r) {
      const double depth_from_front = rows[r].x - rows.front().x;
      const double offset = r == 0 ? 0.0
                                   : depth_from_front * rng_.Uniform(w.min_row_offset_fraction,
                                                                     w.max_row_offset_fraction);
      for (const int b : rows[r].blocks) {
        PalletBlock& k = blocks[b];
        k.y *= 1.0 + scale;
        k.width *= 1.0 - rng_.Uniform(0.0, w.max_block_shrink);
        if (r > 0) {
          k.x += offset + rng_.Uniform(-w.max_block_offset, w.max_block_offset);
          k.y += rng_.Uniform(-w.max_block_offset, w.max_block_offset);
          k.depth *= 1.0 - rng_.Uniform(0.0, w.max_block_shrink);
        }
      }
    }
    std::vector<PalletBlock> kept;
    for (size_t b = 0; b < blocks.size(); ++b)
      if (keep[b]) kept.push_back(blocks[b]);
    StatusOr<PalletModel> worn = PalletModel::Create(
        model.name() + "-worn", model.symmetric_half_turn(), std::move(kept), model.entry_faces());
    if (!worn.ok()) return std::nullopt;
    return *worn;
  }

  std::optional<Pose2d> SamplePalletPose(SceneKind kind) {
    for (int attempt = 0; attempt < kPlacementTries; ++attempt) {
      const double range = rng_.Uniform(options_.min_range, options_.max_range);
      Pose2d pose;
      if (kind == SceneKind::kFrontal) {
        pose = {range, 0.0, rng_.Uniform(-options_.frontal_max_yaw, options_.frontal_max_yaw)};
      } else if (kind == SceneKind::kLongSide || kind == SceneKind::kClosedSide) {
        // The long face's centre at the range and bearing, its normal
        // within long_side_max_yaw (closed_side_max_yaw) of the line of sight.
        const double bearing = rng_.Uniform(-options_.max_bearing, options_.max_bearing);
        const double max_yaw = kind == SceneKind::kLongSide ? options_.long_side_max_yaw
                                                            : options_.closed_side_max_yaw;
        const double yaw = rng_.Uniform(-max_yaw, max_yaw);
        const Pose2d face{range * std::cos(bearing), range * std::sin(bearing),
                          NormalizeAngle(bearing + yaw)};
        pose = Compose(face, model_.EntryFrame(EntryFace::kLong).Inverse());
      } else {
        const double bearing = rng_.Uniform(-options_.max_bearing, options_.max_bearing);
        double yaw = rng_.Uniform(-options_.max_relative_yaw, options_.max_relative_yaw);
        if (kind == SceneKind::kSideOn) {
          const double side = rng_.Bernoulli(0.5) ? 1.0 : -1.0;
          yaw = side * (kPi / 2 + rng_.Uniform(-options_.side_on_max_deviation,
                                               options_.side_on_max_deviation));
        }
        pose = {range * std::cos(bearing), range * std::sin(bearing),
                NormalizeAngle(bearing + yaw)};
      }
      pose = model_.CanonicalPose(pose);
      if (InView(model_, pose, options_.scanner)) return pose;
    }
    return std::nullopt;
  }

  Pose2d SamplePrior(const Pose2d& truth) {
    // Uniform in the disc: radius as the square root of a uniform variate.
    const double rho = options_.prior_position_error * std::sqrt(rng_.Uniform());
    const double phi = rng_.Uniform(-kPi, kPi);
    const double dtheta = rng_.Uniform(-options_.prior_heading_error, options_.prior_heading_error);
    return {truth.x + rho * std::cos(phi), truth.y + rho * std::sin(phi),
            NormalizeAngle(truth.theta + dtheta)};
  }

  // The paper's case A is only well posed when the prior points at the target: a
  // prior nearer the neighbour makes the neighbour the right answer.
  std::optional<Pose2d> SamplePriorNearer(const Pose2d& target, const Pose2d& other) {
    const Eigen::Vector2d other_front = other.Translation();
    const Eigen::Vector2d other_back = model_.EquivalentPose(other).Translation();
    for (int attempt = 0; attempt < kPlacementTries; ++attempt) {
      const Pose2d prior = SamplePrior(target);
      const double to_target = (prior.Translation() - target.Translation()).norm();
      const double to_other = std::min((prior.Translation() - other_front).norm(),
                                       (prior.Translation() - other_back).norm());
      if (to_target < to_other) return prior;
    }
    return std::nullopt;
  }

  // Block-sized with even odds, else a crate; mostly aligned with the pallet
  // (things in a warehouse are stacked square), sometimes at any angle.
  SceneBox SampleBoxShape() {
    const bool block_sized = rng_.Bernoulli(0.5);
    const double lo = block_sized ? kBlockBoxMin : kCrateMin;
    const double hi = block_sized ? kBlockBoxMax : kCrateMax;
    SceneBox box;
    box.size_x = rng_.Uniform(lo, hi);
    box.size_y = rng_.Uniform(lo, hi);
    box.pose.theta =
        rng_.Bernoulli(0.6) ? rng_.Uniform(-0.3, 0.3) : rng_.Uniform(-kPi / 2, kPi / 2);
    return box;
  }

  bool AddBox(const Pose2d& pallet, Scene* scene) {
    const Solid footprint = Footprint(model_, pallet);
    for (int attempt = 0; attempt < kPlacementTries; ++attempt) {
      SceneBox box = SampleBoxShape();
      const double relative_yaw = box.pose.theta;
      const double side = rng_.Bernoulli(0.5) ? 1.0 : -1.0;
      const double along = rng_.Uniform(model_.min_x(), model_.max_x());
      const double gap = rng_.Uniform(options_.box_min_gap, options_.box_max_gap);
      // Half the box's extent across the pallet, so `gap` is to its near side.
      const double half_across = 0.5 * (box.size_x * std::abs(std::sin(relative_yaw)) +
                                        box.size_y * std::abs(std::cos(relative_yaw)));
      const double across =
          side > 0 ? model_.max_y() + gap + half_across : model_.min_y() - gap - half_across;
      box.pose = Compose(pallet, Pose2d{along, across, relative_yaw});
      const Solid solid = BoxSolid(box);
      const double actual_gap = Distance(solid, footprint);
      if (actual_gap < options_.box_min_gap || actual_gap > options_.box_max_gap) continue;
      if (!placement_.Fits(solid)) continue;
      placement_.obstacles.push_back(solid);
      scene->boxes.push_back(box);
      return true;
    }
    return false;
  }

  // A box square to the pallet, 0.5-3 cm from its left or right side or its
  // back: what the scan shows as one object with the pallet.
  bool AddFlushBox(const Pose2d& pallet, Scene* scene) {
    constexpr double kMinGap = 0.005, kMaxGap = 0.03;
    const Solid footprint = Footprint(model_, pallet);
    for (int attempt = 0; attempt < kPlacementTries; ++attempt) {
      SceneBox box = SampleBoxShape();
      box.pose.theta = 0.0;
      const double gap = rng_.Uniform(kMinGap, kMaxGap);
      Pose2d local;
      switch (rng_.UniformIndex(3)) {
        case 0:  // left side, level with the pallet
          local = {rng_.Uniform(model_.min_x(), model_.max_x()),
                   model_.max_y() + gap + 0.5 * box.size_y, 0.0};
          break;
        case 1:  // right side
          local = {rng_.Uniform(model_.min_x(), model_.max_x()),
                   model_.min_y() - gap - 0.5 * box.size_y, 0.0};
          break;
        default:  // behind
          local = {model_.max_x() + gap + 0.5 * box.size_x,
                   rng_.Uniform(model_.min_y(), model_.max_y()), 0.0};
          break;
      }
      box.pose = Compose(pallet, local);
      const Solid solid = BoxSolid(box);
      const double actual_gap = Distance(solid, footprint);
      if (actual_gap < kMinGap || actual_gap > kMaxGap) continue;
      if (!placement_.Fits(solid)) continue;
      placement_.obstacles.push_back(solid);
      scene->boxes.push_back(box);
      return true;
    }
    return false;
  }

  // A pipe (10-20 cm across) or a block-sized box wholly 12-45 cm in front of
  // the pallet's front face, between its outer front blocks: what a real scan
  // shows as "an obstacle in front of the pallet which prevents forking".
  bool BlockOpenings(const Pose2d& pallet, Scene* scene) {
    const std::optional<ForkOpenings> openings = ForkOpeningsOf(model_);
    if (!openings) return false;
    const double lo = openings->min_y, hi = openings->max_y;
    constexpr double kNearest = 0.12, kFarthest = 0.45;
    const bool pipe = rng_.Bernoulli(0.5);
    const double size_out = pipe ? 0.0 : rng_.Uniform(kBlockBoxMin, kBlockBoxMax);
    const double across = pipe ? 2.0 * rng_.Uniform(0.05, 0.10) : rng_.Uniform(0.12, kBlockBoxMax);
    const double depth = pipe ? across : size_out;
    if (hi - lo < across || kFarthest - kNearest < depth) return false;
    const double y = rng_.Uniform(lo + 0.5 * across, hi - 0.5 * across);
    const double out = rng_.Uniform(kNearest, kFarthest - depth) + 0.5 * depth;
    if (pipe) {
      scene->pipes.push_back({pallet.Transform({model_.min_x() - out, y}), 0.5 * across});
      return true;
    }
    SceneBox box;
    box.size_x = size_out;
    box.size_y = across;
    box.pose = Compose(pallet, Pose2d{model_.min_x() - out, y, 0.0});
    // The box must not reach the sensor.
    if (Distance(BoxSolid(box), Circle(Eigen::Vector2d::Zero(), kSensorClearance)) <= 0.0)
      return false;
    scene->boxes.push_back(box);
    return true;
  }

  bool AddPipe(const Pose2d& pallet, Scene* scene) {
    const Solid footprint = Footprint(model_, pallet);
    const Eigen::Vector2d center(0.5 * (model_.min_x() + model_.max_x()),
                                 0.5 * (model_.min_y() + model_.max_y()));
    const double hx = 0.5 * model_.Depth(), hy = 0.5 * model_.Width();
    for (int attempt = 0; attempt < kPlacementTries; ++attempt) {
      const double psi = rng_.Uniform(-kPi, kPi);
      const double radius = rng_.Uniform(options_.pipe_min_radius, options_.pipe_max_radius);
      const double gap = rng_.Uniform(options_.pipe_min_gap, options_.pipe_max_gap);
      const Eigen::Vector2d dir(std::cos(psi), std::sin(psi));
      // Distance from the footprint's centre to its boundary along `dir`.
      const double to_boundary =
          std::min(std::abs(dir.x()) > 1e-9 ? hx / std::abs(dir.x()) : kInfinity,
                   std::abs(dir.y()) > 1e-9 ? hy / std::abs(dir.y()) : kInfinity);
      const ScenePipe pipe{pallet.Transform(center + (to_boundary + gap + radius) * dir), radius};
      const Solid solid = Circle(pipe.center, pipe.radius);
      const double actual_gap = Distance(solid, footprint);
      if (actual_gap < options_.pipe_min_gap || actual_gap > options_.pipe_max_gap) continue;
      if (!placement_.Fits(solid)) continue;
      placement_.obstacles.push_back(solid);
      scene->pipes.push_back(pipe);
      return true;
    }
    return false;
  }

  bool AddWall(const Pose2d& pallet, Scene* scene) {
    const Solid footprint = Footprint(model_, pallet);
    const Eigen::Vector2d center(0.5 * (model_.min_x() + model_.max_x()),
                                 0.5 * (model_.min_y() + model_.max_y()));
    for (int attempt = 0; attempt < kPlacementTries; ++attempt) {
      const double gap = rng_.Uniform(options_.wall_min_gap, options_.wall_max_gap);
      const double tilt = rng_.Uniform(-options_.wall_max_tilt, options_.wall_max_tilt);
      const double length = rng_.Uniform(options_.wall_min_length, options_.wall_max_length);
      const double offset = rng_.Uniform(-0.25 * length, 0.25 * length);
      // In the pallet frame: the wall's normal points away from the pallet,
      // along +x give or take the tilt; its line runs `gap` beyond the
      // footprint's farthest corner along that normal.
      const Eigen::Vector2d normal(std::cos(tilt), std::sin(tilt));
      const Eigen::Vector2d along(-normal.y(), normal.x());
      double reach = -kInfinity;
      for (const double x : {model_.min_x(), model_.max_x()}) {
        for (const double y : {model_.min_y(), model_.max_y()})
          reach = std::max(reach, normal.dot(Eigen::Vector2d(x, y)));
      }
      const Eigen::Vector2d mid =
          center + (reach + gap - normal.dot(center)) * normal + offset * along;
      const SceneWall wall{pallet.Transform(mid - 0.5 * length * along),
                           pallet.Transform(mid + 0.5 * length * along)};
      const Solid solid = Segment(wall.a, wall.b);
      const double actual_gap = Distance(solid, footprint);
      if (actual_gap < options_.wall_min_gap || actual_gap > options_.wall_max_gap) continue;
      if (!placement_.Fits(solid)) continue;
      placement_.obstacles.push_back(solid);
      scene->walls.push_back(wall);
      return true;
    }
    return false;
  }

  std::optional<Pose2d> AddAdjacentPallet(const Pose2d& target, Scene* scene) {
    const Solid footprint = Footprint(model_, target);
    for (int attempt = 0; attempt < kPlacementTries; ++attempt) {
      const double side = rng_.Bernoulli(0.5) ? 1.0 : -1.0;
      const double gap = rng_.Uniform(options_.adjacent_min_gap, options_.adjacent_max_gap);
      const double yaw = rng_.Uniform(-options_.adjacent_max_yaw, options_.adjacent_max_yaw);
      // Pallets set down side by side are not perfectly in line either.
      const double shift = rng_.Uniform(-0.05, 0.05);
      const double across =
          side > 0 ? model_.max_y() + gap - model_.min_y() : model_.min_y() - gap - model_.max_y();
      const Pose2d other = model_.CanonicalPose(Compose(target, Pose2d{shift, across, yaw}));
      const Solid solid = Footprint(model_, other);
      const double actual_gap = Distance(solid, footprint);
      if (actual_gap < options_.adjacent_min_gap || actual_gap > options_.adjacent_max_gap)
        continue;
      if (!placement_.Fits(solid)) continue;
      placement_.obstacles.push_back(solid);
      scene->pallets.push_back({model_, other});
      return other;
    }
    return std::nullopt;
  }

  // Empty scenes: two to five things where the pallet would stand, chosen
  // among block-sized boxes and crates, pipes and short wall pieces.
  bool AddClutter(const Pose2d& phantom, Scene* scene) {
    const int count = 2 + static_cast<int>(rng_.UniformIndex(4));
    for (int i = 0; i < count; ++i) {
      const std::uint64_t what = rng_.UniformIndex(3);
      bool placed = false;
      for (int attempt = 0; attempt < kPlacementTries && !placed; ++attempt) {
        const Eigen::Vector2d local(
            rng_.Uniform(model_.min_x() - kClutterMargin, model_.max_x() + kClutterMargin),
            rng_.Uniform(model_.min_y() - kClutterMargin, model_.max_y() + kClutterMargin));
        const Eigen::Vector2d where = phantom.Transform(local);
        if (what == 0) {
          SceneBox box = SampleBoxShape();
          box.pose = Compose(phantom, Pose2d{local.x(), local.y(), box.pose.theta});
          const Solid solid = BoxSolid(box);
          if (!placement_.Fits(solid)) continue;
          placement_.obstacles.push_back(solid);
          scene->boxes.push_back(box);
        } else if (what == 1) {
          const ScenePipe pipe{where,
                               rng_.Uniform(options_.pipe_min_radius, options_.pipe_max_radius)};
          const Solid solid = Circle(pipe.center, pipe.radius);
          if (!placement_.Fits(solid)) continue;
          placement_.obstacles.push_back(solid);
          scene->pipes.push_back(pipe);
        } else {
          const double length = rng_.Uniform(kWallPieceMin, kWallPieceMax);
          const double heading = phantom.theta + rng_.Uniform(-kPi / 2, kPi / 2);
          const Eigen::Vector2d half =
              0.5 * length * Eigen::Vector2d(std::cos(heading), std::sin(heading));
          const SceneWall wall{where - half, where + half};
          const Solid solid = Segment(wall.a, wall.b);
          if (!placement_.Fits(solid)) continue;
          placement_.obstacles.push_back(solid);
          scene->walls.push_back(wall);
        }
        placed = true;
      }
      if (!placed) return false;
    }
    return true;
  }

  const SceneGeneratorOptions& options_;
  const PalletModel& model_;
  const ApproachCorridor corridor_;
  Rng rng_;
  Placement placement_;
};

bool FiniteIn(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }

// A [min, max] pair of positive lengths up to `limit`.
bool CheckRange(const char* min_name, double min, const char* max_name, double max, double limit,
                std::string* error) {
  if (!(FiniteIn(min, 0.0, limit) && min > 0.0))
    return OptionError(error,
                       std::string(min_name) + ": must be in (0, " + std::to_string(limit) + "]");
  if (!(FiniteIn(max, min, limit)))
    return OptionError(error, std::string(max_name) + ": must be in [" + min_name + ", " +
                                  std::to_string(limit) + "]");
  return true;
}

}  // namespace

const char* SceneKindName(SceneKind kind) {
  switch (kind) {
    case SceneKind::kClean:
      return "clean";
    case SceneKind::kBoxes:
      return "boxes";
    case SceneKind::kPipes:
      return "pipes";
    case SceneKind::kWall:
      return "wall";
    case SceneKind::kAdjacent:
      return "adjacent";
    case SceneKind::kFrontal:
      return "frontal";
    case SceneKind::kEmpty:
      return "empty";
    case SceneKind::kWorn:
      return "worn";
    case SceneKind::kSideOn:
      return "side-on";
    case SceneKind::kBlocked:
      return "blocked";
    case SceneKind::kLongSide:
      return "long-side";
    case SceneKind::kClosedSide:
      return "closed-side";
    case SceneKind::kCorridorBlocked:
      return "corridor-blocked";
    case SceneKind::kCorridorClear:
      return "corridor-clear";
    case SceneKind::kFlushBoxes:
      return "flush-boxes";
  }
  return "unknown";
}

std::vector<SceneKind> AllSceneKinds() {
  return {SceneKind::kClean,           SceneKind::kBoxes,
          SceneKind::kPipes,           SceneKind::kWall,
          SceneKind::kAdjacent,        SceneKind::kFrontal,
          SceneKind::kEmpty,           SceneKind::kWorn,
          SceneKind::kSideOn,          SceneKind::kBlocked,
          SceneKind::kLongSide,        SceneKind::kClosedSide,
          SceneKind::kCorridorBlocked, SceneKind::kCorridorClear,
          SceneKind::kFlushBoxes};
}

StatusOr<SceneKind> ParseSceneKind(const std::string& name) {
  std::string known;
  for (const SceneKind kind : AllSceneKinds()) {
    if (name == SceneKindName(kind)) return kind;
    known += (known.empty() ? "" : ", ") + std::string(SceneKindName(kind));
  }
  return Status::InvalidArgument("unknown scene kind '" + name + "' (kinds: " + known + ")");
}

bool SceneGeneratorOptions::IsValid(std::string* error) const {
  std::string scanner_error;
  if (!scanner.IsValid(&scanner_error)) return OptionError(error, "scanner." + scanner_error);
  if (!(FiniteIn(wear.min_row_offset_fraction, -0.3, 0.3) &&
        FiniteIn(wear.max_row_offset_fraction, wear.min_row_offset_fraction, 0.3)))
    return OptionError(error, "wear.row_offset_fraction: need -0.3 <= min <= max <= 0.3");
  if (!(FiniteIn(wear.min_width_scale, -0.2, 0.2) &&
        FiniteIn(wear.max_width_scale, wear.min_width_scale, 0.2)))
    return OptionError(error, "wear.width_scale: need -0.2 <= min <= max <= 0.2");
  if (!FiniteIn(wear.max_block_shrink, 0.0, 0.6))
    return OptionError(error, "wear.max_block_shrink: must be in [0, 0.6]");
  if (!FiniteIn(wear.max_block_offset, 0.0, 0.05))
    return OptionError(error, "wear.max_block_offset: must be in [0, 0.05] m");
  if (!FiniteIn(wear.missing_block_probability, 0.0, 1.0))
    return OptionError(error, "wear.missing_block_probability: must be in [0, 1]");
  if (!FiniteIn(wear.column_board_probability, 0.0, 1.0))
    return OptionError(error, "wear.column_board_probability: must be in [0, 1]");
  if (!FiniteIn(min_range, kSensorClearance + 0.1, 1000.0))
    return OptionError(error, "min_range: must be at least 0.4 m");
  if (!FiniteIn(max_range, min_range, scanner.beams.range_max) ||
      max_range >= scanner.beams.range_max)
    return OptionError(error, "max_range: must be in [min_range, scanner range_max)");
  if (!FiniteIn(max_bearing, 0.0, kPi))
    return OptionError(error, "max_bearing: must be in [0, pi]");
  if (!FiniteIn(max_relative_yaw, 0.0, kPi / 2))
    return OptionError(
        error, "max_relative_yaw: must be in [0, pi/2] (beyond it the back face is the front)");
  if (!FiniteIn(frontal_max_yaw, 0.0, kPi / 4))
    return OptionError(error, "frontal_max_yaw: must be in [0, pi/4]");
  if (!FiniteIn(side_on_max_deviation, 0.0, kPi / 6))
    return OptionError(error, "side_on_max_deviation: must be in [0, pi/6]");
  if (!FiniteIn(long_side_max_yaw, 0.0, kPi / 4))
    return OptionError(error,
                       "long_side_max_yaw: must be in [0, pi/4] (beyond it the short face is "
                       "the squarer)");
  if (!FiniteIn(closed_side_max_yaw, 0.0, kPi / 4))
    return OptionError(error, "closed_side_max_yaw: must be in [0, pi/4]");
  if (std::string sub; !truck.IsValid(&sub)) return OptionError(error, sub);
  if (std::string sub; !docking.IsValid(&sub)) return OptionError(error, sub);
  if (!(FiniteIn(corridor_min_distance, 0.0, 5.0) && corridor_min_distance > 0.0))
    return OptionError(error, "corridor_min_distance: must be in (0, 5] m");
  if (!FiniteIn(corridor_clear_margin, 0.0, 2.0))
    return OptionError(error, "corridor_clear_margin: must be in [0, 2] m");
  if (!(FiniteIn(corridor_clear_max_offset, 0.0, 3.0) && corridor_clear_max_offset > 0.0))
    return OptionError(error, "corridor_clear_max_offset: must be in (0, 3] m");
  if (!(std::isfinite(search.radius) && search.radius > 0.0))
    return OptionError(error, "search.radius: must be positive");
  if (!(FiniteIn(search.angle, 0.0, kPi) && search.angle > 0.0))
    return OptionError(error, "search.angle: must be in (0, pi]");
  if (!FiniteIn(prior_position_error, 0.0, search.radius))
    return OptionError(error,
                       "prior_position_error: must be in [0, search.radius] so the pallet is in "
                       "the search window");
  if (!FiniteIn(prior_heading_error, 0.0, search.angle))
    return OptionError(error,
                       "prior_heading_error: must be in [0, search.angle] so the pallet is in "
                       "the search window");
  if (!CheckRange("box_min_gap", box_min_gap, "box_max_gap", box_max_gap, 5.0, error) ||
      !CheckRange("pipe_min_radius", pipe_min_radius, "pipe_max_radius", pipe_max_radius, 1.0,
                  error) ||
      !CheckRange("pipe_min_gap", pipe_min_gap, "pipe_max_gap", pipe_max_gap, 5.0, error) ||
      !CheckRange("wall_min_gap", wall_min_gap, "wall_max_gap", wall_max_gap, 5.0, error) ||
      !CheckRange("wall_min_length", wall_min_length, "wall_max_length", wall_max_length, 100.0,
                  error) ||
      !CheckRange("adjacent_min_gap", adjacent_min_gap, "adjacent_max_gap", adjacent_max_gap, 5.0,
                  error))
    return false;
  if (!FiniteIn(wall_max_tilt, 0.0, kPi / 4))
    return OptionError(error, "wall_max_tilt: must be in [0, pi/4]");
  if (!FiniteIn(adjacent_max_yaw, 0.0, kPi / 8))
    return OptionError(error, "adjacent_max_yaw: must be in [0, pi/8]");
  return true;
}

Status CheckModelForKind(SceneKind kind, const PalletModel& model) {
  const bool four_way = model.HasEntryFace(EntryFace::kLong);
  if (kind == SceneKind::kLongSide && !four_way)
    return Status::InvalidArgument(
        "'long-side' scenes need a model entered from its long side (a "
        "four-way pallet such as euro or half_euro); '" +
        model.name() + "' is not");
  if (kind == SceneKind::kClosedSide && four_way)
    return Status::InvalidArgument(
        "'closed-side' scenes need a two-way model, whose long sides "
        "are closed (such as gma_48x40); '" +
        model.name() + "' is entered from its long side too");
  return Status::Ok();
}

StatusOr<GeneratedScene> GenerateScene(SceneKind kind, std::uint64_t seed,
                                       const SceneGeneratorOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) return Status::InvalidArgument(error);
  std::optional<PalletModel> builtin;
  if (!options.model) {
    auto euro = BuiltinModel(kDefaultModelName);
    if (!euro.ok()) return euro.status();
    builtin = std::move(euro).value();
  }
  const PalletModel& model = options.model ? *options.model : *builtin;
  if (Status fits = CheckModelForKind(kind, model); !fits.ok()) return fits;
  const StatusOr<ApproachCorridor> corridor =
      ComputeApproachCorridor(model.Width(), options.truck, options.docking);
  if (!corridor.ok()) return corridor.status();
  Generator generator(options, model, *corridor, seed);
  for (int attempt = 0; attempt < kSceneTries; ++attempt) {
    if (auto scene = generator.TryGenerate(kind)) return std::move(*scene);
  }
  return Status::FailedPrecondition(std::string("could not place a '") + SceneKindName(kind) +
                                    "' scene with these options (ranges, gaps or field of view "
                                    "leave no room)");
}

}  // namespace palletdock
