#include "core/localize/acceptance_check.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "core/model/builtin_models.h"
#include "core/scan/scan_averaging.h"
#include "tests/localize/scene_fixture.h"

namespace palletdock {
namespace {

TEST(AcceptanceTest, TruePoseAcceptedShiftedPoseRejected) {
  SceneGeneratorOptions options;
  const PalletModel euro = *BuiltinModel("euro");
  int accepted_true = 0, accepted_shifted = 0;
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    const GeneratedScene scene = *GenerateScene(SceneKind::kClean, seed, options);
    const LocalizeRequest request = SimulatedRequest(scene, options, seed);
    const AveragedScan scan = *AverageScans(request.scans);
    accepted_true += TestAcceptance(euro, *scene.target, scan, AcceptanceOptions{}).accepted;
    // 10 cm off along the front face: the simulated points fall beside the blocks.
    const Pose2d shifted = Compose(*scene.target, Pose2d{0.0, 0.10, 0.0});
    const AcceptanceResult r = TestAcceptance(euro, shifted, scan, AcceptanceOptions{});
    accepted_shifted += r.accepted;
    if (!r.accepted) {
      EXPECT_FALSE(r.reason.empty());
    }
  }
  EXPECT_GE(accepted_true, 29);
  EXPECT_EQ(accepted_shifted, 0);
}

TEST(AcceptanceTest, CentroidOffsetPointsFromTheModelToTheData) {
  SceneGeneratorOptions options;
  const PalletModel euro = *BuiltinModel("euro");
  const GeneratedScene scene = *GenerateScene(SceneKind::kClean, 4, options);
  const AveragedScan scan = *AverageScans(SimulatedRequest(scene, options, 4).scans);
  // Pose 2 cm too far along the line of sight: the offset pulls it back.
  const Eigen::Vector2d los = scene.target->Translation().normalized();
  Pose2d off = *scene.target;
  off.x += 0.02 * los.x();
  off.y += 0.02 * los.y();
  const AcceptanceResult r = TestAcceptance(euro, off, scan, AcceptanceOptions{});
  EXPECT_LT(r.centroid_offset.dot(los), -0.01);
}

// Beams a point filter removed are unknown evidence, except where their
// return lay beyond the model's face: then the beam went through where the
// pose puts a block, and that contradicts the pose whatever it met.
TEST(AcceptanceTest, FilteredReturnsBeyondTheModelStillContradictIt) {
  SceneGeneratorOptions options;
  const PalletModel euro = *BuiltinModel("euro");
  const GeneratedScene scene = *GenerateScene(SceneKind::kClean, 6, options);
  AveragedScan scan = *AverageScans(SimulatedRequest(scene, options, 6).scans);
  // Filter every return, as if vision had said none of them is the pallet.
  scan.filtered.assign(scan.ranges.size(), false);
  scan.removed_ranges.assign(scan.ranges.size(), std::numeric_limits<double>::quiet_NaN());
  for (size_t i = 0; i < scan.ranges.size(); ++i) {
    if (!scan.IsReturn(static_cast<int>(i))) continue;
    scan.filtered[i] = true;
    scan.removed_ranges[i] = scan.ranges[i];
    scan.ranges[i] = std::numeric_limits<double>::quiet_NaN();
    scan.return_count[i] = 0;
  }
  const Eigen::Vector2d los = scene.target->Translation().normalized();
  auto along_sight = [&](double metres) {
    Pose2d p = *scene.target;
    p.x += metres * los.x();
    p.y += metres * los.y();
    return p;
  };
  // 40 cm nearer than the pallet: the removed returns lie behind its faces.
  const AcceptanceResult nearer = TestAcceptance(euro, along_sight(-0.4), scan, {});
  EXPECT_FALSE(nearer.accepted);
  EXPECT_GT(nearer.see_through, 10);
  EXPECT_GE(nearer.see_through, nearer.simulated_points / 2);
  // 40 cm farther: the removed returns are mostly in front of it, no
  // evidence (only beams through the real pallet's openings reach beyond).
  const AcceptanceResult farther = TestAcceptance(euro, along_sight(0.4), scan, {});
  EXPECT_LT(farther.see_through, nearer.see_through / 4);
  EXPECT_LT(farther.simulated_points, nearer.simulated_points / 4);
}

// The scene's pallet rebuilt from the euro model's blocks after `change`,
// scanned at the scene's true pose: the truth is the scene's, the pallet is
// what a real one may be.
template <typename Change>
AveragedScan ScanOfChangedPallet(GeneratedScene scene, const SceneGeneratorOptions& options,
                                 std::uint64_t seed, Change change) {
  std::vector<PalletBlock> blocks = BuiltinModel("euro")->blocks();
  change(&blocks);
  scene.scene.pallets[0].model = *PalletModel::Create("changed", true, blocks);
  return *AverageScans(SimulatedRequest(scene, options, seed).scans);
}

// A pallet seen along its side shows no short face to dock at: even its true
// pose is not accepted at that face, and the reason says why (the localizer
// then finds a four-way pallet at its long face).
TEST(AcceptanceTest, SideOnPalletsTruePoseShowsNoFront) {
  SceneGeneratorOptions options;
  const PalletModel euro = *BuiltinModel("euro");
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const GeneratedScene scene = *GenerateScene(SceneKind::kSideOn, seed, options);
    ASSERT_FALSE(scene.target.has_value());
    const AveragedScan scan = *AverageScans(SimulatedRequest(scene, options, seed).scans);
    const AcceptanceResult r = TestAcceptance(euro, scene.pallets[0], scan, {});
    EXPECT_FALSE(r.accepted) << "seed " << seed;
    EXPECT_NE(r.reason.find("front face"), std::string::npos) << r.reason;
  }
}

// A front block the beams reach but that is not there (two boxes and a gap
// look like that, a real pallet never does) rejects the true pose of the
// rest; with whole_front_row off the rest alone may pass.
TEST(AcceptanceTest, AFrontBlockMissingRejectsThePose) {
  SceneGeneratorOptions options;
  const PalletModel euro = *BuiltinModel("euro");
  int rejected_for_it = 0, accepted_without_the_rule = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const GeneratedScene scene = *GenerateScene(SceneKind::kClean, seed, options);
    const AveragedScan scan = ScanOfChangedPallet(scene, options, seed, [](auto* blocks) {
      // The euro model's first block is a front-row corner block.
      ASSERT_NEAR((*blocks)[0].x, 0.5 * (*blocks)[0].depth, 1e-9);
      blocks->erase(blocks->begin());
    });
    const AcceptanceResult r = TestAcceptance(euro, *scene.target, scan, {});
    EXPECT_FALSE(r.accepted) << "seed " << seed;
    rejected_for_it += r.reason.find("front row") != std::string::npos;
    AcceptanceOptions lenient;
    lenient.whole_front_row = false;
    accepted_without_the_rule += TestAcceptance(euro, *scene.target, scan, lenient).accepted;
  }
  // Seen from the other corner the missing block may be hidden by its
  // neighbour: then it is not "in view" and other rules decide.
  EXPECT_GE(rejected_for_it, 15);
  EXPECT_GT(accepted_without_the_rule, 0);
}

// Rows behind the front 4 cm deeper than drawn (and not estimated: the test
// alone, without the localizer's deviation estimate) stay within the gate
// that grows with depth; the paper's fixed 3 cm gate rejects most of them.
TEST(AcceptanceTest, RowsOffTheirDrawingPassTheGateThatGrowsWithDepth) {
  SceneGeneratorOptions options;
  const PalletModel euro = *BuiltinModel("euro");
  int accepted = 0, accepted_fixed_gate = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const GeneratedScene scene = *GenerateScene(SceneKind::kClean, seed, options);
    const AveragedScan scan = ScanOfChangedPallet(scene, options, seed, [](auto* blocks) {
      for (PalletBlock& b : *blocks)
        if (b.x > 0.2) b.x += 0.04;
    });
    accepted += TestAcceptance(euro, *scene.target, scan, {}).accepted;
    AcceptanceOptions fixed;
    fixed.match_distance_per_depth = 0.0;
    accepted_fixed_gate += TestAcceptance(euro, *scene.target, scan, fixed).accepted;
  }
  EXPECT_GE(accepted, 19);
  EXPECT_LE(accepted_fixed_gate, 10);
}

// The point of beam i of `scan` in the pallet's frame at `pose`, or nothing
// for a beam without a return.
std::optional<Eigen::Vector2d> InPalletFrame(const AveragedScan& scan, int i, const Pose2d& pose) {
  if (!scan.IsReturn(i)) return std::nullopt;
  const double a = scan.geometry.BeamAngle(i);
  return pose.InverseTransform(scan.ranges[i] * Eigen::Vector2d(std::cos(a), std::sin(a)));
}

bool OnBlock(const PalletBlock& b, const Eigen::Vector2d& q, double margin) {
  return std::abs(q.x() - b.x) <= 0.5 * b.depth + margin &&
         std::abs(q.y() - b.y) <= 0.5 * b.width + margin;
}

// A front block hidden behind something nearer, beside the pallet (a box at
// the pallet's corner seen obliquely): the rest of the true pose would pass,
// but the face the forks enter is not seen whole, so the pose is not taken.
TEST(AcceptanceTest, AHiddenFrontBlockRejectsThePose) {
  SceneGeneratorOptions options;
  const PalletModel euro = *BuiltinModel("euro");
  int hidden_scenes = 0, rejected_for_it = 0, accepted_without_the_rule = 0;
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    const GeneratedScene scene = *GenerateScene(SceneKind::kClean, seed, options);
    AveragedScan scan = *AverageScans(SimulatedRequest(scene, options, seed).scans);
    const Pose2d& truth = *scene.target;
    // Every return of front corner block 0 brought to half its range, where
    // it must lie beside the pallet's width for "hidden" to be the case.
    int moved = 0;
    bool beside = true;
    for (int i = 0; i < scan.geometry.beam_count; ++i) {
      const auto q = InPalletFrame(scan, i, truth);
      if (!q || !OnBlock(euro.blocks()[0], *q, 0.02)) continue;
      scan.ranges[i] *= 0.5;
      const auto nearer = InPalletFrame(scan, i, truth);
      beside = beside && (nearer->y() < euro.min_y() - 0.05 || nearer->y() > euro.max_y() + 0.05);
      ++moved;
    }
    if (moved < 4 || !beside) continue;
    ++hidden_scenes;
    const AcceptanceResult r = TestAcceptance(euro, truth, scan, {});
    EXPECT_FALSE(r.accepted) << "seed " << seed;
    rejected_for_it += r.reason.find("hidden behind nearer returns") != std::string::npos;
    AcceptanceOptions lenient;
    lenient.front_row_unhidden = false;
    accepted_without_the_rule += TestAcceptance(euro, truth, scan, lenient).accepted;
  }
  ASSERT_GE(hidden_scenes, 5);
  EXPECT_EQ(rejected_for_it, hidden_scenes);
  EXPECT_GE(accepted_without_the_rule, hidden_scenes / 2);
}

// A pose whose front row reaches outside the scanner's field of view cannot
// show that row whole: on real scans such poses were one column of blocks
// matched along a wall, the rest of the "pallet" where no beam goes.
TEST(AcceptanceTest, AFrontBlockOutsideTheFieldOfViewRejectsThePose) {
  SceneGeneratorOptions options;
  const PalletModel euro = *BuiltinModel("euro");
  int cut_scenes = 0, rejected_for_it = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const GeneratedScene scene = *GenerateScene(SceneKind::kClean, seed, options);
    AveragedScan scan = *AverageScans(SimulatedRequest(scene, options, seed).scans);
    const Pose2d& truth = *scene.target;
    // The field of view cut just past the middle of the front row: the
    // beams from the first up to the front centre block's centre bearing.
    const PalletBlock& centre = euro.blocks()[1];
    ASSERT_NEAR(centre.y, 0.5 * (euro.min_y() + euro.max_y()), 1e-9);
    const Eigen::Vector2d c = truth.Transform({centre.x, centre.y});
    const int last = static_cast<int>((std::atan2(c.y(), c.x()) - scan.geometry.angle_min) /
                                      scan.geometry.angle_increment);
    if (last <= 0 || last >= scan.geometry.beam_count) continue;
    // Beams 0 to `last` kept: the front corner block at the larger bearing is
    // now outside the field of view.
    scan.geometry.beam_count = last + 1;
    scan.ranges.resize(last + 1);
    scan.return_count.resize(last + 1);
    ++cut_scenes;
    const AcceptanceResult r = TestAcceptance(euro, truth, scan, {});
    EXPECT_FALSE(r.accepted) << "seed " << seed;
    rejected_for_it += r.reason.find("outside the scanner's field of view") != std::string::npos;
  }
  ASSERT_GE(cut_scenes, 15);
  EXPECT_GE(rejected_for_it, cut_scenes - 2);
}

// Three blocks in a row with nothing seen behind them (posts, rack legs; the
// rows behind a pallet's front are always seen, through the fork openings
// or past its end) are not a pallet. Here the front row stands alone and
// what the beams met behind it was removed by a point filter (unknown
// evidence): only the rule on the blocks behind the front rejects it.
TEST(AcceptanceTest, AFrontRowWithNothingBehindIsNotAPallet) {
  SceneGeneratorOptions options;
  const PalletModel euro = *BuiltinModel("euro");
  int rejected_for_it = 0, accepted_without_the_rule = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const GeneratedScene scene = *GenerateScene(SceneKind::kClean, seed, options);
    AveragedScan scan = ScanOfChangedPallet(scene, options, seed, [](auto* blocks) {
      blocks->erase(std::remove_if(blocks->begin(), blocks->end(),
                                   [](const PalletBlock& b) { return b.x > 0.2; }),
                    blocks->end());
    });
    const Pose2d& truth = *scene.target;
    scan.filtered.assign(scan.ranges.size(), false);
    scan.removed_ranges.assign(scan.ranges.size(), std::numeric_limits<double>::quiet_NaN());
    for (int i = 0; i < scan.geometry.beam_count; ++i) {
      const auto q = InPalletFrame(scan, i, truth);
      const bool on_front_row = q && q->x() < euro.blocks()[0].depth + 0.03;
      if (on_front_row) continue;
      scan.filtered[i] = true;  // removed, range unknown
      scan.ranges[i] = std::numeric_limits<double>::quiet_NaN();
      scan.return_count[i] = 0;
    }
    const AcceptanceResult r = TestAcceptance(euro, truth, scan, {});
    EXPECT_FALSE(r.accepted) << "seed " << seed;
    rejected_for_it += r.reason.find("behind the front row") != std::string::npos;
    AcceptanceOptions lenient;
    lenient.min_blocks_behind_front = 0;
    accepted_without_the_rule += TestAcceptance(euro, truth, scan, lenient).accepted;
  }
  EXPECT_EQ(rejected_for_it, 20);
  EXPECT_GE(accepted_without_the_rule, 15);
}

// Puts an object `width` wide across the fork openings' centre line,
// `distance` in front of the face the forks enter (pallet frame y from
// `y_from`), into the scan: each beam crossing it returns there.
void PutObstacleInFront(const PalletModel& model, const Pose2d& pose, double distance,
                        double y_from, double width, AveragedScan* scan) {
  const Pose2d front = model.CanonicalPose(pose);
  for (int i = 0; i < scan->geometry.beam_count; ++i) {
    const double a = scan->geometry.BeamAngle(i);
    const Eigen::Vector2d d(std::cos(a), std::sin(a));
    // q(t) = front^-1(t d) is affine in t: solve q.x = min_x - distance.
    const Eigen::Vector2d q0 = front.InverseTransform(Eigen::Vector2d::Zero());
    const Eigen::Vector2d q1 = front.InverseTransform(d) - q0;
    if (std::abs(q1.x()) < 1e-9) continue;
    const double t = (model.min_x() - distance - q0.x()) / q1.x();
    const Eigen::Vector2d q = q0 + t * q1;
    if (t <= 0.0 || q.y() < y_from || q.y() > y_from + width) continue;
    if (scan->IsReturn(i) && scan->ranges[i] < t) continue;
    scan->ranges[i] = t;
    scan->return_count[i] = 1;
  }
}

// A clean scene's true pallet pose and its averaged scans.
struct CleanView {
  Pose2d truth;
  AveragedScan scan;
};

CleanView CleanSceneScan(std::uint64_t seed) {
  const SceneGeneratorOptions options;
  const GeneratedScene scene = *GenerateScene(SceneKind::kClean, seed, options);
  return {*scene.target, *AverageScans(SimulatedRequest(scene, options, seed).scans)};
}

// A pallet whose fork openings are blocked (a box, a person in front of
// them) cannot be picked and is not taken; a strap or a mixed pixel there,
// narrower than a fork, does not block it.
TEST(AcceptanceTest, AnObstacleInFrontOfTheOpeningsRejectsThePose) {
  const PalletModel euro = *BuiltinModel("euro");
  int blocked = 0, narrow_accepted = 0, unchecked_accepted = 0, clear_accepted = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const CleanView view = CleanSceneScan(seed);
    const AveragedScan& clear = view.scan;
    const Pose2d& truth = view.truth;
    clear_accepted += TestAcceptance(euro, truth, clear, {}).accepted;
    AveragedScan box = clear;
    PutObstacleInFront(euro, truth, 0.3, -0.1, 0.2, &box);
    const AcceptanceResult r = TestAcceptance(euro, truth, box, {});
    EXPECT_FALSE(r.accepted) << "seed " << seed;
    // The object may also hide a front block from the sensor, and another
    // rule rejects it first; where nothing else does, this rule does.
    AcceptanceOptions unchecked;
    unchecked.approach_depth = 0.0;
    const bool passes_the_rest = TestAcceptance(euro, truth, box, unchecked).accepted;
    unchecked_accepted += passes_the_rest;
    blocked += passes_the_rest && r.code == RejectionCode::kApproachBlocked;
    AveragedScan strap = clear;
    PutObstacleInFront(euro, truth, 0.3, 0.1, 0.03, &strap);
    narrow_accepted += TestAcceptance(euro, truth, strap, {}).accepted;
  }
  EXPECT_GE(clear_accepted, 19);
  EXPECT_GE(unchecked_accepted, 10);
  EXPECT_EQ(blocked, unchecked_accepted);
  EXPECT_EQ(narrow_accepted, clear_accepted);
}

// Puts a thin solid from a to b (the front pose's frame) into the scan: each
// beam that crosses it nearer than its return now returns there. Returns how
// many beams hit it.
int PutSegmentInFront(const PalletModel& model, const Pose2d& pose, const Eigen::Vector2d& a,
                      const Eigen::Vector2d& b, AveragedScan* scan) {
  const Pose2d front = model.CanonicalPose(pose);
  const Eigen::Vector2d pa = front.Transform(a), pb = front.Transform(b);
  int hits = 0;
  for (int i = 0; i < scan->geometry.beam_count; ++i) {
    const double angle = scan->geometry.BeamAngle(i);
    const Eigen::Vector2d d(std::cos(angle), std::sin(angle));
    // t d = pa + u (pb - pa), solved for t (range) and u (along the segment).
    Eigen::Matrix2d m;
    m << d, pa - pb;
    if (std::abs(m.determinant()) < 1e-12) continue;
    const Eigen::Vector2d tu = m.inverse() * pa;
    if (tu.x() <= 0.0 || tu.y() < 0.0 || tu.y() > 1.0) continue;
    if (scan->IsReturn(i) && scan->ranges[i] < tu.x()) continue;
    scan->ranges[i] = tu.x();
    scan->return_count[i] = 1;
    ++hits;
  }
  return hits;
}

// An object in front of a fork opening is measured whole, also where it
// comes nearer the face than the face's own scatter: a real object slanting
// from 8-12 cm before a real pallet's opening toward its face had only part
// of its length past the face margin and was taken for noise. A thin thing
// lying against the face (nearer than the face margin all along) is still
// no obstacle.
TEST(AcceptanceTest, AnObjectSlantingTowardTheFaceIsMeasuredWhole) {
  const PalletModel euro = *BuiltinModel("euro");
  int passes_the_rest = 0, rejected_as_obstacle = 0, against_face = 0, against_face_accepted = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const CleanView view = CleanSceneScan(seed);
    const AveragedScan& clear = view.scan;
    const Pose2d& truth = view.truth;
    if (!TestAcceptance(euro, truth, clear, {}).accepted) continue;
    // 11 cm long, from 4.5 cm out to 11 cm out and 9 cm across the opening:
    // only 5 cm of it lie past the 8 cm face margin.
    const double x0 = euro.min_x();
    AveragedScan slanting = clear;
    // Seen end-on by a beam or two, no sensor can tell its size.
    constexpr int kBeamsToSeeItsSize = 5;
    if (PutSegmentInFront(euro, truth, {x0 - 0.045, -0.22}, {x0 - 0.11, -0.13}, &slanting) <
        kBeamsToSeeItsSize)
      continue;
    AcceptanceOptions unchecked;
    unchecked.approach_depth = 0.0;
    if (TestAcceptance(euro, truth, slanting, unchecked).accepted) {
      ++passes_the_rest;
      const AcceptanceResult r = TestAcceptance(euro, truth, slanting, {});
      rejected_as_obstacle += !r.accepted && r.code == RejectionCode::kApproachBlocked;
    }
    AveragedScan lying = clear;
    PutSegmentInFront(euro, truth, {x0 - 0.045, -0.20}, {x0 - 0.07, -0.05}, &lying);
    if (TestAcceptance(euro, truth, lying, unchecked).accepted) {
      ++against_face;
      against_face_accepted += TestAcceptance(euro, truth, lying, {}).accepted;
    }
  }
  ASSERT_GE(passes_the_rest, 10);
  EXPECT_EQ(rejected_as_obstacle, passes_the_rest);
  ASSERT_GE(against_face, 10);
  EXPECT_EQ(against_face_accepted, against_face);
}

}  // namespace
}  // namespace palletdock
