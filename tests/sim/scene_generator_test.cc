#include "core/sim/scene_generator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "core/geometry/angle.h"
#include "core/model/builtin_models.h"
#include "core/sim/lidar_simulator.h"

namespace palletdock {
namespace {

constexpr int kSeeds = 200;
// Outlines are sampled this finely, so a sampled distance overstates the
// true one by at most half of it.
constexpr double kSampleStep = 0.002;

PalletModel Euro() { return BuiltinModel("euro").value(); }

GeneratedScene Generate(SceneKind kind, std::uint64_t seed,
                        const SceneGeneratorOptions& options = {}) {
  auto scene = GenerateScene(kind, seed, options);
  EXPECT_TRUE(scene.ok()) << SceneKindName(kind) << " seed " << seed << ": "
                          << scene.status().ToString();
  return std::move(scene).value();
}

// Distance from p to the pallet's footprint rectangle, 0 inside it.
double FootprintDistance(const PalletModel& model, const Pose2d& pose, const Eigen::Vector2d& p) {
  const Eigen::Vector2d q = pose.InverseTransform(p);
  const double dx = std::max({model.min_x() - q.x(), 0.0, q.x() - model.max_x()});
  const double dy = std::max({model.min_y() - q.y(), 0.0, q.y() - model.max_y()});
  return std::hypot(dx, dy);
}

std::vector<Eigen::Vector2d> SamplePolyline(const std::vector<Eigen::Vector2d>& v, bool closed) {
  std::vector<Eigen::Vector2d> out;
  const size_t edges = closed ? v.size() : v.size() - 1;
  for (size_t i = 0; i < edges; ++i) {
    const Eigen::Vector2d& a = v[i];
    const Eigen::Vector2d& b = v[(i + 1) % v.size()];
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / kSampleStep)));
    for (int k = 0; k <= n; ++k) out.push_back(a + (b - a) * (static_cast<double>(k) / n));
  }
  return out;
}

std::vector<Eigen::Vector2d> FootprintCorners(const PalletModel& m, const Pose2d& pose) {
  return {pose.Transform({m.min_x(), m.min_y()}), pose.Transform({m.max_x(), m.min_y()}),
          pose.Transform({m.max_x(), m.max_y()}), pose.Transform({m.min_x(), m.max_y()})};
}

// Smallest distance between a sampled outline and the pallet's footprint.
double Gap(const PalletModel& model, const Pose2d& pose, const std::vector<Eigen::Vector2d>& pts) {
  double gap = INFINITY;
  for (const auto& p : pts) gap = std::min(gap, FootprintDistance(model, pose, p));
  return gap;
}

// Everything in the scene that is not the target pallet, as outlines.
SceneOutlines ObstacleOutlines(const GeneratedScene& g) {
  Scene obstacles = g.scene;
  if (!obstacles.pallets.empty()) obstacles.pallets.erase(obstacles.pallets.begin());
  return obstacles.Outlines();
}

// Points on the outline of everything but the first pallet; a pallet's own
// column boards (walls inside its footprint) are left out.
std::vector<Eigen::Vector2d> ObstaclePoints(const GeneratedScene& g) {
  std::vector<Eigen::Vector2d> points;
  for (const SceneBox& box : g.scene.boxes) {
    for (const auto& p : SamplePolyline(box.Corners(), true)) points.push_back(p);
  }
  for (const ScenePipe& pipe : g.scene.pipes) {
    for (int k = 0; k < 64; ++k) {
      const double a = 2.0 * kPi * k / 64;
      points.push_back(pipe.center + pipe.radius * Eigen::Vector2d(std::cos(a), std::sin(a)));
    }
  }
  const PalletModel& first = g.scene.pallets.front().model;
  const Pose2d& at = g.scene.pallets.front().pose;
  auto inside_first = [&](const Eigen::Vector2d& p) {
    const Eigen::Vector2d q = at.InverseTransform(p);
    return q.x() >= first.min_x() - 1e-9 && q.x() <= first.max_x() + 1e-9 &&
           q.y() >= first.min_y() - 1e-9 && q.y() <= first.max_y() + 1e-9;
  };
  for (const SceneWall& wall : g.scene.walls) {
    if (inside_first(wall.a) && inside_first(wall.b)) continue;
    for (const auto& p : SamplePolyline({wall.a, wall.b}, false)) points.push_back(p);
  }
  for (size_t i = 1; i < g.scene.pallets.size(); ++i) {
    const ScenePallet& other = g.scene.pallets[i];
    for (const auto& p : SamplePolyline(FootprintCorners(other.model, other.pose), true))
      points.push_back(p);
  }
  return points;
}

// Invariants every scene with a target must keep.
void CheckTargetScene(const GeneratedScene& g, const SceneGeneratorOptions& options,
                      const PalletModel& model, bool frontal) {
  ASSERT_TRUE(g.target);
  const Pose2d& t = *g.target;
  ASSERT_FALSE(g.scene.pallets.empty());
  ASSERT_FALSE(g.pallets.empty());
  EXPECT_NEAR(g.pallets[0].x, t.x, 1e-12);
  EXPECT_NEAR(g.scene.pallets[0].pose.x, t.x, 1e-12);
  EXPECT_NEAR(g.scene.pallets[0].pose.theta, t.theta, 1e-12);

  // The reported pose of a symmetric model is the one whose front face is nearer.
  EXPECT_LE(t.Translation().norm(), model.EquivalentPose(t).Translation().norm());
  const double range = t.Translation().norm();
  EXPECT_GE(range, options.min_range - 1e-12);
  EXPECT_LE(range, options.max_range + 1e-12);
  const double bearing = std::atan2(t.y, t.x);
  if (frontal) {
    EXPECT_NEAR(t.y, 0.0, 1e-12);
    EXPECT_LE(std::abs(t.theta), options.frontal_max_yaw + 1e-12);
  } else {
    EXPECT_LE(std::abs(bearing), options.max_bearing + 1e-12);
    EXPECT_LE(std::abs(AngleDifference(t.theta, bearing)), options.max_relative_yaw + 1e-12);
  }

  // The target lies in the search window around the prior.
  ASSERT_TRUE(g.prior);
  EXPECT_LE((g.prior->Translation() - t.Translation()).norm(), options.prior_position_error);
  EXPECT_LE(std::abs(AngleDifference(g.prior->theta, t.theta)), options.prior_heading_error);
  EXPECT_LE(options.prior_position_error, g.search.radius);
  EXPECT_LE(options.prior_heading_error, g.search.angle);

  // No obstacle overlaps the target.
  for (const SceneBox& box : g.scene.boxes)
    EXPECT_GT(Gap(model, t, SamplePolyline(box.Corners(), true)), 0.0);
  for (const ScenePipe& pipe : g.scene.pipes)
    EXPECT_GT(FootprintDistance(model, t, pipe.center) - pipe.radius, 0.0);
  // A worn pallet's column boards (walls from block to block inside its own
  // outline) are the pallet's, not an obstacle.
  auto inside = [&](const Eigen::Vector2d& p) {
    const Eigen::Vector2d q = t.InverseTransform(p);
    return q.x() >= model.min_x() - 1e-9 && q.x() <= model.max_x() + 1e-9 &&
           q.y() >= model.min_y() - 1e-9 && q.y() <= model.max_y() + 1e-9;
  };
  for (const SceneWall& wall : g.scene.walls) {
    if (inside(wall.a) && inside(wall.b)) continue;
    EXPECT_GT(Gap(model, t, SamplePolyline({wall.a, wall.b}, false)), 0.0);
  }

  // Nothing stands in the approach corridor, by hand from the options: the
  // forks' part from the face out to the standoff, as wide as the face; the
  // truck's from there to where the final straight begins, as wide as it.
  for (const Eigen::Vector2d& p : ObstaclePoints(g)) {
    const Eigen::Vector2d q = t.InverseTransform(p);
    const double out = model.min_x() - q.x(), y = q.y() - 0.5 * (model.min_y() + model.max_y());
    const bool forks =
        out >= 0.0 && out <= options.docking.standoff && std::abs(y) <= 0.5 * model.Width();
    const bool truck = out >= options.docking.standoff &&
                       out <= options.docking.standoff + options.docking.final_approach_length &&
                       std::abs(y) <= 0.5 * options.truck.width;
    EXPECT_FALSE(forks || truck) << "obstacle point " << out << " m out, " << y << " across";
  }

  // Nothing stands between the sensor and the front face.
  const SceneOutlines obstacles = ObstacleOutlines(g);
  for (int k = 0; k <= 40; ++k) {
    const double y = model.min_y() + (model.max_y() - model.min_y()) * k / 40.0;
    const Eigen::Vector2d p = t.Transform({model.min_x(), y});
    Ray2d ray;
    ray.direction = p.normalized();
    const auto hit = obstacles.Cast(ray);
    EXPECT_TRUE(!hit || hit->range > p.norm()) << "front face point " << k << " is hidden";
  }

  // An ideal scanner sees the target.
  ScannerSpec ideal;
  ideal.beams = options.scanner.beams;
  auto scan = SimulateScans(g.scene, ideal, 1, 1);
  ASSERT_TRUE(scan.ok());
  const auto segments = model.SegmentsAt(t);
  int on_target = 0;
  for (int i = 0; i < static_cast<int>(scan->front().ranges.size()); ++i) {
    if (!scan->front().IsReturn(i)) continue;
    const double a = scan->front().BeamAngle(i), r = scan->front().ranges[i];
    const Eigen::Vector2d p(r * std::cos(a), r * std::sin(a));
    for (const Segment2d& s : segments) {
      if (DistanceToSegment(p, s) < 1e-6) {
        ++on_target;
        break;
      }
    }
  }
  EXPECT_GE(on_target, 5);
}

TEST(SceneGeneratorTest, ParseSceneKindKnowsEveryKindAndListsThem) {
  for (const SceneKind kind : AllSceneKinds()) {
    auto parsed = ParseSceneKind(SceneKindName(kind));
    ASSERT_TRUE(parsed.ok());
    EXPECT_EQ(*parsed, kind);
  }
  auto bad = ParseSceneKind("crowded");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
  for (const char* name :
       {"clean", "boxes", "pipes", "wall", "adjacent", "frontal", "empty", "long-side",
        "closed-side", "corridor-blocked", "corridor-clear", "flush-boxes"})
    EXPECT_NE(bad.status().message().find(name), std::string::npos) << name;
}

TEST(SceneGeneratorTest, CleanScenesHoldOnePalletInTheWindow) {
  const SceneGeneratorOptions options;
  for (int seed = 0; seed < kSeeds; ++seed) {
    SCOPED_TRACE(seed);
    const GeneratedScene g = Generate(SceneKind::kClean, seed, options);
    EXPECT_EQ(g.scene.pallets.size(), 1u);
    EXPECT_TRUE(g.scene.boxes.empty() && g.scene.pipes.empty() && g.scene.walls.empty());
    CheckTargetScene(g, options, Euro(), false);
  }
}

TEST(SceneGeneratorTest, FrontalScenesSitOnTheAxisSquareToTheBeams) {
  const SceneGeneratorOptions options;
  for (int seed = 0; seed < kSeeds; ++seed) {
    SCOPED_TRACE(seed);
    const GeneratedScene g = Generate(SceneKind::kFrontal, seed, options);
    CheckTargetScene(g, options, Euro(), true);
    // The beam straight ahead hits the front face's centre, the pallet origin.
    ScannerSpec ideal;
    ideal.beams = options.scanner.beams;
    const LaserScan scan = SimulateScans(g.scene, ideal, 1, 1)->front();
    EXPECT_NEAR(scan.ranges[380], g.target->x, 1e-9);
  }
}

TEST(SceneGeneratorTest, BoxesStandBesideThePallet) {
  const SceneGeneratorOptions options;
  int block_sized = 0, crates = 0;
  for (int seed = 0; seed < kSeeds; ++seed) {
    SCOPED_TRACE(seed);
    const GeneratedScene g = Generate(SceneKind::kBoxes, seed, options);
    CheckTargetScene(g, options, Euro(), false);
    EXPECT_GE(g.scene.boxes.size(), 1u);
    EXPECT_LE(g.scene.boxes.size(), 3u);
    for (const SceneBox& box : g.scene.boxes) {
      const double gap = Gap(Euro(), *g.target, SamplePolyline(box.Corners(), true));
      EXPECT_GE(gap, options.box_min_gap - 1e-9);
      EXPECT_LE(gap, options.box_max_gap + kSampleStep);
      // Beside: level with the pallet along its depth, off to one side.
      const Eigen::Vector2d local = g.target->InverseTransform(box.pose.Translation());
      EXPECT_GE(local.x(), Euro().min_x() - 1e-9);
      EXPECT_LE(local.x(), Euro().max_x() + 1e-9);
      EXPECT_GT(std::abs(local.y()), 0.5 * Euro().Width());
      if (std::max(box.size_x, box.size_y) <= 0.18) ++block_sized;
      if (std::min(box.size_x, box.size_y) >= 0.2) ++crates;
    }
  }
  EXPECT_GT(block_sized, kSeeds / 5);
  EXPECT_GT(crates, kSeeds / 5);
}

TEST(SceneGeneratorTest, FlushBoxesStandAgainstThePalletsSidesOrBack) {
  const SceneGeneratorOptions options;
  int beside = 0, behind = 0;
  for (int seed = 0; seed < kSeeds; ++seed) {
    SCOPED_TRACE(seed);
    const GeneratedScene g = Generate(SceneKind::kFlushBoxes, seed, options);
    CheckTargetScene(g, options, Euro(), false);
    EXPECT_GE(g.scene.boxes.size(), 1u);
    EXPECT_LE(g.scene.boxes.size(), 3u);
    for (const SceneBox& box : g.scene.boxes) {
      const double gap = Gap(Euro(), *g.target, SamplePolyline(box.Corners(), true));
      EXPECT_GE(gap, 0.005 - 1e-9);
      EXPECT_LE(gap, 0.03 + kSampleStep);
      const Eigen::Vector2d local = g.target->InverseTransform(box.pose.Translation());
      // Never in front of the face the forks enter.
      EXPECT_GT(local.x(), Euro().min_x());
      if (local.x() > Euro().max_x()) {
        ++behind;
      } else {
        EXPECT_GT(std::abs(local.y()), 0.5 * Euro().Width());
        ++beside;
      }
    }
  }
  EXPECT_GT(beside, kSeeds / 5);
  EXPECT_GT(behind, kSeeds / 5);
}

TEST(SceneGeneratorTest, PipesStandAroundThePallet) {
  const SceneGeneratorOptions options;
  for (int seed = 0; seed < kSeeds; ++seed) {
    SCOPED_TRACE(seed);
    const GeneratedScene g = Generate(SceneKind::kPipes, seed, options);
    CheckTargetScene(g, options, Euro(), false);
    EXPECT_GE(g.scene.pipes.size(), 1u);
    for (const ScenePipe& pipe : g.scene.pipes) {
      EXPECT_GE(pipe.radius, 0.03);
      EXPECT_LE(pipe.radius, 0.10);
      const double gap = FootprintDistance(Euro(), *g.target, pipe.center) - pipe.radius;
      EXPECT_GE(gap, options.pipe_min_gap - 1e-9);
      EXPECT_LE(gap, options.pipe_max_gap + 1e-9);
    }
  }
}

TEST(SceneGeneratorTest, WallRunsCloseBehindTheBackFace) {
  const SceneGeneratorOptions options;
  for (int seed = 0; seed < kSeeds; ++seed) {
    SCOPED_TRACE(seed);
    const GeneratedScene g = Generate(SceneKind::kWall, seed, options);
    CheckTargetScene(g, options, Euro(), false);
    ASSERT_EQ(g.scene.walls.size(), 1u);
    const SceneWall& wall = g.scene.walls[0];
    const double gap = Gap(Euro(), *g.target, SamplePolyline({wall.a, wall.b}, false));
    EXPECT_GE(gap, options.wall_min_gap - 1e-9);
    EXPECT_LE(gap, options.wall_max_gap + kSampleStep);
    const double length = (wall.b - wall.a).norm();
    EXPECT_GE(length, options.wall_min_length);
    EXPECT_LE(length, options.wall_max_length);
    // Behind: where the wall passes the pallet's centre line it is beyond the back face.
    const Eigen::Vector2d a = g.target->InverseTransform(wall.a);
    const Eigen::Vector2d b = g.target->InverseTransform(wall.b);
    ASSERT_LT(a.y() * b.y(), 0.0);
    const double x_on_axis = a.x() + (b.x() - a.x()) * (-a.y()) / (b.y() - a.y());
    EXPECT_GT(x_on_axis, Euro().max_x());
    // Roughly parallel to the back face, i.e. to the pallet's y axis.
    const double direction = std::atan2(b.y() - a.y(), b.x() - a.x());
    const double off_parallel = std::min(std::abs(AngleDifference(direction, kPi / 2)),
                                         std::abs(AngleDifference(direction, -kPi / 2)));
    EXPECT_LE(off_parallel, options.wall_max_tilt + 1e-9);
  }
}

TEST(SceneGeneratorTest, AdjacentPalletIsCloseAndThePriorPointsAtTheTarget) {
  const SceneGeneratorOptions options;
  int left = 0;
  for (int seed = 0; seed < kSeeds; ++seed) {
    SCOPED_TRACE(seed);
    const GeneratedScene g = Generate(SceneKind::kAdjacent, seed, options);
    CheckTargetScene(g, options, Euro(), false);
    ASSERT_EQ(g.scene.pallets.size(), 2u);
    ASSERT_EQ(g.pallets.size(), 2u);
    const Pose2d& other = g.pallets[1];
    EXPECT_NEAR(g.scene.pallets[1].pose.x, other.x, 1e-12);
    const double gap =
        Gap(Euro(), *g.target, SamplePolyline(FootprintCorners(Euro(), other), true));
    EXPECT_GE(gap, options.adjacent_min_gap - 1e-9);
    EXPECT_LE(gap, options.adjacent_max_gap + kSampleStep);
    // Side by side: same heading give or take, offset across the pallet.
    EXPECT_LE(std::abs(AngleDifference(other.theta, g.target->theta)),
              options.adjacent_max_yaw + 1e-9);
    const Eigen::Vector2d local = g.target->InverseTransform(other.Translation());
    EXPECT_LE(std::abs(local.x()), 0.1);
    EXPECT_GT(std::abs(local.y()), Euro().Width());
    left += local.y() > 0 ? 1 : 0;
    const double to_target = (g.prior->Translation() - g.target->Translation()).norm();
    const double to_other = (g.prior->Translation() - other.Translation()).norm();
    EXPECT_LT(to_target, to_other);
  }
  EXPECT_GT(left, kSeeds / 4);
  EXPECT_LT(left, 3 * kSeeds / 4);
}

TEST(SceneGeneratorTest, EmptyScenesHaveClutterAndAPriorButNoPallet) {
  const SceneGeneratorOptions options;
  for (int seed = 0; seed < kSeeds; ++seed) {
    SCOPED_TRACE(seed);
    const GeneratedScene g = Generate(SceneKind::kEmpty, seed, options);
    EXPECT_FALSE(g.target);
    EXPECT_TRUE(g.pallets.empty());
    EXPECT_TRUE(g.scene.pallets.empty());
    ASSERT_TRUE(g.prior);
    const size_t clutter = g.scene.boxes.size() + g.scene.pipes.size() + g.scene.walls.size();
    EXPECT_GE(clutter, 2u);
    EXPECT_LE(clutter, 5u);
    // Where the pallet would be: every object's reference point within the
    // prior's error, the pallet's size and the clutter margin of the prior.
    const double reach = options.prior_position_error + Euro().BoundingRadius() + 0.3 + 1e-9;
    for (const SceneBox& box : g.scene.boxes)
      EXPECT_LE((box.pose.Translation() - g.prior->Translation()).norm(), reach);
    for (const ScenePipe& pipe : g.scene.pipes)
      EXPECT_LE((pipe.center - g.prior->Translation()).norm(), reach);
    for (const SceneWall& wall : g.scene.walls)
      EXPECT_LE((0.5 * (wall.a + wall.b) - g.prior->Translation()).norm(), reach);
    // Clutter is clear of the sensor.
    for (const ScenePipe& pipe : g.scene.pipes) EXPECT_GT(pipe.center.norm() - pipe.radius, 0.3);
  }
}

// The long face of a pallet at `pose`, found from its footprint alone: the
// midpoint of the footprint side `model.Depth()` long nearer the sensor, and
// the heading from it to the footprint's centre.
Pose2d NearerLongFace(const PalletModel& model, const Pose2d& pose) {
  const std::vector<Eigen::Vector2d> c = FootprintCorners(model, pose);
  const Eigen::Vector2d centre = 0.25 * (c[0] + c[1] + c[2] + c[3]);
  // Corners 0-1 and 2-3 run along x, the long sides of a drawn model.
  const Eigen::Vector2d a = 0.5 * (c[0] + c[1]), b = 0.5 * (c[2] + c[3]);
  const Eigen::Vector2d mid = a.norm() < b.norm() ? a : b;
  const Eigen::Vector2d in = centre - mid;
  return {mid.x(), mid.y(), std::atan2(in.y(), in.x())};
}

// Long-side scenes: a four-way pallet whose long face, squarely enough in
// view, is where it is to be entered; the truth's entry pose is that face's
// centre, heading into the pallet, found here from the footprint.
TEST(SceneGeneratorTest, LongSideScenesShowTheLongFaceToEnter) {
  for (const char* name : {"euro", "half_euro"}) {
    SceneGeneratorOptions options;
    options.model = BuiltinModel(name).value();
    const PalletModel& model = *options.model;
    for (int seed = 0; seed < kSeeds; ++seed) {
      SCOPED_TRACE(std::string(name) + " seed " + std::to_string(seed));
      const GeneratedScene g = Generate(SceneKind::kLongSide, seed, options);
      EXPECT_EQ(g.verdict, LocalizeVerdict::kPickable);
      EXPECT_FALSE(g.target);  // not at its short face
      ASSERT_EQ(g.pallets.size(), 1u);
      ASSERT_EQ(g.scene.pallets.size(), 1u);
      EXPECT_TRUE(g.scene.boxes.empty() && g.scene.pipes.empty() && g.scene.walls.empty());
      ASSERT_TRUE(g.entry_face && g.entry_pose);
      EXPECT_EQ(*g.entry_face, EntryFace::kLong);
      const Pose2d& p = g.pallets[0];
      // The model-frame pose is canonical: its short front face the nearer.
      EXPECT_LE(p.Translation().norm(), model.EquivalentPose(p).Translation().norm() + 1e-12);
      const Pose2d face = NearerLongFace(model, p);
      const Pose2d& e = *g.entry_pose;
      EXPECT_NEAR(e.x, face.x, 1e-9);
      EXPECT_NEAR(e.y, face.y, 1e-9);
      EXPECT_NEAR(AngleDifference(e.theta, face.theta), 0.0, 1e-9);
      // Range and bearing of the face's centre as every kind's; its normal
      // within long_side_max_yaw of the line of sight.
      const double range = e.Translation().norm(), bearing = std::atan2(e.y, e.x);
      EXPECT_GE(range, options.min_range - 1e-9);
      EXPECT_LE(range, options.max_range + 1e-9);
      EXPECT_LE(std::abs(bearing), options.max_bearing + 1e-9);
      EXPECT_LE(std::abs(AngleDifference(e.theta, bearing)), options.long_side_max_yaw + 1e-9);
      // Its short faces are 65 deg or more off the line of sight to them.
      for (const Pose2d& front : {p, model.EquivalentPose(p)}) {
        const double to = std::atan2(front.y, front.x);
        EXPECT_GE(std::abs(AngleDifference(front.theta, to)), DegToRad(65.0) - 1e-9);
      }
      // The prior is about the entry pose, the pose a localizer reports.
      ASSERT_TRUE(g.prior);
      EXPECT_LE((g.prior->Translation() - e.Translation()).norm(), options.prior_position_error);
      EXPECT_LE(std::abs(AngleDifference(g.prior->theta, e.theta)), options.prior_heading_error);
      // An ideal scanner sees the whole long face: every beam towards it
      // returns from the pallet, at the face line or behind its blocks.
      ScannerSpec ideal;
      ideal.beams = options.scanner.beams;
      const auto scan = SimulateScans(g.scene, ideal, 1, 1);
      ASSERT_TRUE(scan.ok());
      int returns = 0;
      for (int i = 0; i < static_cast<int>(scan->front().ranges.size()); ++i) {
        if (!scan->front().IsReturn(i)) continue;
        const double a = scan->front().BeamAngle(i), r = scan->front().ranges[i];
        const Eigen::Vector2d q = e.InverseTransform({r * std::cos(a), r * std::sin(a)});
        if (std::abs(q.y()) < 0.5 * model.Depth() && std::abs(q.x()) < 1e-6) ++returns;
      }
      EXPECT_GE(returns, 5);  // blocks of the long face hit square on
    }
  }
}

// Closed-side scenes: a two-way pallet along its closed side shows no entry.
TEST(SceneGeneratorTest, ClosedSideScenesShowNoEntry) {
  SceneGeneratorOptions options;
  options.model = BuiltinModel("gma_48x40").value();
  const PalletModel& model = *options.model;
  for (int seed = 0; seed < kSeeds; ++seed) {
    SCOPED_TRACE(seed);
    const GeneratedScene g = Generate(SceneKind::kClosedSide, seed, options);
    EXPECT_EQ(g.verdict, LocalizeVerdict::kNoEntryInView);
    EXPECT_FALSE(g.target || g.entry_face || g.entry_pose);
    ASSERT_EQ(g.pallets.size(), 1u);
    const Pose2d side = NearerLongFace(model, g.pallets[0]);
    const double bearing = std::atan2(side.y, side.x);
    EXPECT_LE(std::abs(AngleDifference(side.theta, bearing)), options.closed_side_max_yaw + 1e-9);
    // Its short faces are 80 deg or more off the line of sight to them.
    for (const Pose2d& front : {g.pallets[0], model.EquivalentPose(g.pallets[0])}) {
      const double to = std::atan2(front.y, front.x);
      EXPECT_GE(std::abs(AngleDifference(front.theta, to)), DegToRad(80.0));
    }
    ASSERT_TRUE(g.prior);
    EXPECT_LE((g.prior->Translation() - g.pallets[0].Translation()).norm(),
              options.prior_position_error);
  }
  // A EUR pallet's long sides are entered: it has no closed side.
  EXPECT_EQ(GenerateScene(SceneKind::kClosedSide, 1).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(GenerateScene(SceneKind::kLongSide, 1, options).status().code(),
            StatusCode::kInvalidArgument);
}

// A four-way pallet seen side-on is a long-side view; a two-way one shows no entry.
TEST(SceneGeneratorTest, SideOnTruthFollowsTheModelsEntryFaces) {
  const GeneratedScene euro = Generate(SceneKind::kSideOn, 5);
  EXPECT_EQ(euro.verdict, LocalizeVerdict::kPickable);
  ASSERT_TRUE(euro.entry_face && euro.entry_pose);
  EXPECT_EQ(*euro.entry_face, EntryFace::kLong);
  const Pose2d face = NearerLongFace(Euro(), euro.pallets[0]);
  EXPECT_NEAR(euro.entry_pose->x, face.x, 1e-9);
  EXPECT_NEAR(euro.entry_pose->y, face.y, 1e-9);
  SceneGeneratorOptions gma;
  gma.model = BuiltinModel("gma_48x40").value();
  const GeneratedScene closed = Generate(SceneKind::kSideOn, 5, gma);
  EXPECT_EQ(closed.verdict, LocalizeVerdict::kNoEntryInView);
  EXPECT_FALSE(closed.entry_face);
}

// Corridor scenes, by hand from the defaults: the truck (1.05 m) sweeps 0.3 to
// 1.1 m before the face on its final straight. The blocked kind's obstacle
// lies wholly 0.65 to 1.1 m out within +-0.525 m; the control's as far out,
// 0.625 to 1.025 m (half width + 0.1 to 0.5) beside the axis at its nearest.
// Neither hides a front block from the sensor; the control hides no part of
// the face.
TEST(SceneGeneratorTest, CorridorScenesPutOneObstacleInOrBesideTheCorridor) {
  const SceneGeneratorOptions options;
  const PalletModel euro = Euro();
  for (const SceneKind kind : {SceneKind::kCorridorBlocked, SceneKind::kCorridorClear}) {
    const bool blocked = kind == SceneKind::kCorridorBlocked;
    int pipes = 0;
    for (int seed = 0; seed < kSeeds; ++seed) {
      SCOPED_TRACE(std::string(SceneKindName(kind)) + " seed " + std::to_string(seed));
      const GeneratedScene g = Generate(kind, seed, options);
      EXPECT_EQ(g.verdict, blocked ? LocalizeVerdict::kBlocked : LocalizeVerdict::kPickable);
      ASSERT_TRUE(g.entry_face && g.entry_pose);
      EXPECT_EQ(*g.entry_face, EntryFace::kShort);
      ASSERT_EQ(g.scene.pipes.size() + g.scene.boxes.size(), 1u);
      EXPECT_TRUE(g.scene.walls.empty());
      pipes += static_cast<int>(g.scene.pipes.size());
      const Pose2d& t = g.pallets[0];
      EXPECT_NEAR(g.entry_pose->x, t.x, 1e-12);
      if (blocked) {
        EXPECT_FALSE(g.target);
      } else {
        CheckTargetScene(g, options, euro, false);
      }
      double nearest_across = INFINITY;
      for (const Eigen::Vector2d& p : ObstaclePoints(g)) {
        const Eigen::Vector2d q = t.InverseTransform(p);
        EXPECT_GE(-q.x(), 0.65 - 1e-9);
        EXPECT_LE(-q.x(), 1.1 + 1e-9);
        nearest_across = std::min(nearest_across, std::abs(q.y()));
        if (blocked) {
          EXPECT_LE(std::abs(q.y()), 0.525 + 1e-9);
        }
      }
      if (!blocked) {
        EXPECT_GE(nearest_across, 0.625 - kSampleStep);
        EXPECT_LE(nearest_across, 1.025 + 1e-9);
      }
      // Every front block's face is seen from the sensor past the obstacle.
      const SceneOutlines obstacles = ObstacleOutlines(g);
      for (const PalletBlock& b : euro.blocks()) {
        if (b.x - 0.5 * b.depth > 1e-9) continue;  // not in the front row
        for (int k = 0; k <= 10; ++k) {
          const double y = b.y - 0.5 * b.width + b.width * k / 10.0;
          const Eigen::Vector2d p = t.Transform({0.0, y});
          Ray2d ray;
          ray.direction = p.normalized();
          const auto hit = obstacles.Cast(ray);
          EXPECT_TRUE(!hit || hit->range > p.norm()) << "front block point at y " << y;
        }
      }
    }
    // Both shapes, about evenly.
    EXPECT_GT(pipes, kSeeds / 4);
    EXPECT_LT(pipes, 3 * kSeeds / 4);
  }
}

TEST(SceneGeneratorTest, SameSeedSameSceneOtherSeedOtherScene) {
  SceneGeneratorOptions gma;
  gma.model = BuiltinModel("gma_48x40").value();
  for (const SceneKind kind : AllSceneKinds()) {
    SCOPED_TRACE(SceneKindName(kind));
    // closed-side needs a two-way pallet; every other kind shows the default EUR.
    const SceneGeneratorOptions options =
        kind == SceneKind::kClosedSide ? gma : SceneGeneratorOptions{};
    const GeneratedScene a = Generate(kind, 99, options);
    const GeneratedScene b = Generate(kind, 99, options);
    const GeneratedScene c = Generate(kind, 100, options);
    ASSERT_TRUE(a.prior && b.prior && c.prior);
    EXPECT_EQ(a.prior->x, b.prior->x);
    EXPECT_EQ(a.prior->theta, b.prior->theta);
    EXPECT_NE(a.prior->x, c.prior->x);
    ASSERT_EQ(a.scene.boxes.size(), b.scene.boxes.size());
    for (size_t i = 0; i < a.scene.boxes.size(); ++i)
      EXPECT_EQ(a.scene.boxes[i].pose.y, b.scene.boxes[i].pose.y);
    ASSERT_EQ(a.scene.walls.size(), b.scene.walls.size());
    for (size_t i = 0; i < a.scene.walls.size(); ++i)
      EXPECT_EQ(a.scene.walls[i].a, b.scene.walls[i].a);
  }
}

TEST(SceneGeneratorTest, OtherModelsScannersAndNoPrior) {
  for (const char* name : {"half_euro", "gma_48x40"}) {
    SceneGeneratorOptions options;
    options.model = BuiltinModel(name).value();
    options.scanner = SickOem1000();
    for (const SceneKind kind : AllSceneKinds()) {
      if (!CheckModelForKind(kind, *options.model).ok()) {
        EXPECT_EQ(GenerateScene(kind, 1, options).status().code(), StatusCode::kInvalidArgument);
        continue;
      }
      for (int seed = 0; seed < 10; ++seed) {
        SCOPED_TRACE(std::string(name) + " " + SceneKindName(kind) + " " + std::to_string(seed));
        const GeneratedScene g = Generate(kind, seed, options);
        if (kind == SceneKind::kSideOn || kind == SceneKind::kBlocked ||
            kind == SceneKind::kLongSide || kind == SceneKind::kClosedSide ||
            kind == SceneKind::kCorridorBlocked) {
          // Its short face is not in view or cannot be entered: no target.
          EXPECT_FALSE(g.target);
          EXPECT_EQ(g.scene.pallets.size(), 1u);
          if (kind == SceneKind::kBlocked || kind == SceneKind::kCorridorBlocked) {
            EXPECT_EQ(g.scene.pipes.size() + g.scene.boxes.size(), 1u);
            EXPECT_EQ(g.verdict, LocalizeVerdict::kBlocked);
          }
        } else if (kind != SceneKind::kEmpty) {
          CheckTargetScene(g, options, *options.model, kind == SceneKind::kFrontal);
        }
      }
    }
  }
  SceneGeneratorOptions no_prior;
  no_prior.give_prior = false;
  for (const SceneKind kind : AllSceneKinds()) {
    if (kind == SceneKind::kClosedSide) continue;  // not with the default EUR pallet
    EXPECT_FALSE(Generate(kind, 3, no_prior).prior);
  }
}

TEST(SceneGeneratorTest, BadOptionsAreRejectedWithTheField) {
  struct Case {
    const char* field;
    std::function<void(SceneGeneratorOptions*)> spoil;
  };
  const Case cases[] = {
      {"scanner.range_sigma", [](SceneGeneratorOptions* o) { o->scanner.range_sigma = -1; }},
      {"min_range", [](SceneGeneratorOptions* o) { o->min_range = 0.1; }},
      {"max_range", [](SceneGeneratorOptions* o) { o->max_range = 1.0; }},
      {"max_range", [](SceneGeneratorOptions* o) { o->max_range = 40.0; }},
      {"max_bearing", [](SceneGeneratorOptions* o) { o->max_bearing = -0.1; }},
      {"max_relative_yaw", [](SceneGeneratorOptions* o) { o->max_relative_yaw = 2.0; }},
      {"frontal_max_yaw", [](SceneGeneratorOptions* o) { o->frontal_max_yaw = NAN; }},
      {"search.radius", [](SceneGeneratorOptions* o) { o->search.radius = 0.0; }},
      {"search.angle", [](SceneGeneratorOptions* o) { o->search.angle = 4.0; }},
      {"prior_position_error", [](SceneGeneratorOptions* o) { o->prior_position_error = 1.5; }},
      {"prior_heading_error", [](SceneGeneratorOptions* o) { o->prior_heading_error = 2.0; }},
      {"box_min_gap", [](SceneGeneratorOptions* o) { o->box_min_gap = 0.0; }},
      {"box_max_gap", [](SceneGeneratorOptions* o) { o->box_max_gap = 0.01; }},
      {"pipe_max_radius", [](SceneGeneratorOptions* o) { o->pipe_max_radius = 0.01; }},
      {"pipe_min_gap", [](SceneGeneratorOptions* o) { o->pipe_min_gap = -0.1; }},
      {"wall_max_gap", [](SceneGeneratorOptions* o) { o->wall_max_gap = 10.0; }},
      {"wall_min_length", [](SceneGeneratorOptions* o) { o->wall_min_length = 0.0; }},
      {"wall_max_tilt", [](SceneGeneratorOptions* o) { o->wall_max_tilt = 1.0; }},
      {"adjacent_max_gap", [](SceneGeneratorOptions* o) { o->adjacent_max_gap = 0.0; }},
      {"adjacent_max_yaw", [](SceneGeneratorOptions* o) { o->adjacent_max_yaw = 1.0; }},
      {"long_side_max_yaw", [](SceneGeneratorOptions* o) { o->long_side_max_yaw = 1.0; }},
      {"closed_side_max_yaw", [](SceneGeneratorOptions* o) { o->closed_side_max_yaw = -0.1; }},
      {"truck.width", [](SceneGeneratorOptions* o) { o->truck.width = NAN; }},
      {"docking.final_approach_length",
       [](SceneGeneratorOptions* o) { o->docking.final_approach_length = -1.0; }},
      {"corridor_min_distance", [](SceneGeneratorOptions* o) { o->corridor_min_distance = 0.0; }},
      {"corridor_clear_margin", [](SceneGeneratorOptions* o) { o->corridor_clear_margin = -0.1; }},
      {"corridor_clear_max_offset",
       [](SceneGeneratorOptions* o) { o->corridor_clear_max_offset = 0.0; }},
  };
  for (const Case& c : cases) {
    SceneGeneratorOptions options;
    c.spoil(&options);
    std::string error;
    EXPECT_FALSE(options.IsValid(&error)) << c.field;
    EXPECT_EQ(error.rfind(c.field, 0), 0u) << "expected '" << c.field << "' in: " << error;
    auto scene = GenerateScene(SceneKind::kClean, 1, options);
    ASSERT_FALSE(scene.ok());
    EXPECT_EQ(scene.status().code(), StatusCode::kInvalidArgument);
  }
}

TEST(SceneGeneratorTest, ImpossibleLayoutFailsInsteadOfLooping) {
  // A scanner seeing +-1 deg cannot hold a 0.8 m wide pallet at 1.5-4.5 m.
  SceneGeneratorOptions options;
  options.scanner.beams.angle_min = DegToRad(-1.0);
  options.scanner.beams.beam_count = 9;
  auto scene = GenerateScene(SceneKind::kClean, 1, options);
  ASSERT_FALSE(scene.ok());
  EXPECT_EQ(scene.status().code(), StatusCode::kFailedPrecondition);
}

// The bounding-circle culling in SceneOutlines::Cast is only a speed-up: over
// every scene kind, rays from the sensor and from offset origins (as the
// footprint rays have) hit the same solid at the same range as the plain
// test of every segment.
TEST(SceneGeneratorTest, GroupedRayCastingEqualsCastingEverySegment) {
  const SceneKind kinds[] = {SceneKind::kClean, SceneKind::kBoxes,    SceneKind::kPipes,
                             SceneKind::kWall,  SceneKind::kAdjacent, SceneKind::kFrontal,
                             SceneKind::kEmpty};
  int hits = 0, rays = 0;
  for (SceneKind kind : kinds) {
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
      const GeneratedScene generated = Generate(kind, seed);
      const SceneOutlines grouped = generated.scene.Outlines();
      const Scene& scene = generated.scene;
      ASSERT_EQ(grouped.groups.size(), scene.pallets.size() + scene.boxes.size());
      SceneOutlines plain = grouped;
      plain.groups.clear();
      for (int i = 0; i < 400; ++i) {
        Ray2d ray;
        ray.origin = Eigen::Vector2d(0.01 * ((i % 7) - 3), 0.005 * ((i % 5) - 2));
        const double angle = -kPi + 2.0 * kPi * i / 400.0;
        // Some direction vectors are not unit: the cast must not assume it.
        ray.direction = (1.0 + 0.5 * (i % 3)) * Eigen::Vector2d(std::cos(angle), std::sin(angle));
        const auto a = grouped.Cast(ray);
        const auto b = plain.Cast(ray);
        ++rays;
        ASSERT_EQ(a.has_value(), b.has_value()) << SceneKindName(kind) << " seed " << seed;
        if (!a) continue;
        ++hits;
        EXPECT_EQ(a->solid, b->solid);
        EXPECT_EQ(a->range, b->range);
      }
    }
  }
  // The comparison must have seen plenty of hits and misses both.
  EXPECT_GT(hits, rays / 10);
  EXPECT_LT(hits, rays);
}

}  // namespace
}  // namespace palletdock
