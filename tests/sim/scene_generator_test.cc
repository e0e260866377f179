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
  for (const char* name : {"clean", "boxes", "pipes", "wall", "adjacent", "frontal", "empty"})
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

TEST(SceneGeneratorTest, SameSeedSameSceneOtherSeedOtherScene) {
  for (const SceneKind kind : AllSceneKinds()) {
    const GeneratedScene a = Generate(kind, 99);
    const GeneratedScene b = Generate(kind, 99);
    const GeneratedScene c = Generate(kind, 100);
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
      for (int seed = 0; seed < 10; ++seed) {
        SCOPED_TRACE(std::string(name) + " " + SceneKindName(kind) + " " + std::to_string(seed));
        const GeneratedScene g = Generate(kind, seed, options);
        if (kind == SceneKind::kSideOn || kind == SceneKind::kBlocked) {
          // A pallet whose front is not in view or cannot be entered: no target.
          EXPECT_FALSE(g.target);
          EXPECT_EQ(g.scene.pallets.size(), 1u);
          if (kind == SceneKind::kBlocked) {
            EXPECT_EQ(g.scene.pipes.size() + g.scene.boxes.size(), 1u);
          }
        } else if (kind != SceneKind::kEmpty) {
          CheckTargetScene(g, options, *options.model, kind == SceneKind::kFrontal);
        }
      }
    }
  }
  SceneGeneratorOptions no_prior;
  no_prior.give_prior = false;
  for (const SceneKind kind : AllSceneKinds()) EXPECT_FALSE(Generate(kind, 3, no_prior).prior);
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
