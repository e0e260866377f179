#ifndef PALLETDOCK_CORE_SIM_SCENE_GENERATOR_H_
#define PALLETDOCK_CORE_SIM_SCENE_GENERATOR_H_

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/geometry/angle.h"
#include "core/geometry/pose2d.h"
#include "core/localize/localize_verdict.h"
#include "core/localize/localizer.h"
#include "core/model/entry_face.h"
#include "core/model/pallet_model.h"
#include "core/planning/approach_corridor.h"
#include "core/planning/docking_goal.h"
#include "core/sim/scanner.h"
#include "core/sim/scene.h"

namespace palletdock {

// The scene families the localizer is measured on; the ambiguous cases are
// the paper's (docs/accuracy.md).
enum class SceneKind {
  kClean,            // one pallet in view, nothing else
  kBoxes,            // one to three boxes beside the pallet, some block-sized (case B)
  kPipes,            // vertical pipes around the pallet (the paper's disturbance)
  kWall,             // a long wall just behind the pallet's back face
  kAdjacent,         // a second pallet of the same model side by side (case A)
  kFrontal,          // pallet on the sensor's x axis, front face square to the beams (case C)
  kEmpty,            // no pallet: clutter where one would be, still with a prior
  kWorn,             // one pallet that departs from its model as real ones do (see PalletWear)
  kSideOn,           // one pallet along its side, short front edge-on (four-way: kLong in view)
  kBlocked,          // one pallet with a pipe or box in front of its fork openings: not pickable
  kLongSide,         // a four-way pallet seen along its long side: entered there (EntryFace::kLong)
  kClosedSide,       // a two-way pallet seen along its closed long side: no entry in view
  kCorridorBlocked,  // a pipe or box in the approach corridor, 0.65 m or more out: blocked
  kCorridorClear,    // the same obstacle beside the corridor: pickable (the control)
  // Boxes standing flush (0.5-3 cm) against the pallet's sides or back: the
  // LIDAR sees them as part of the pallet; a camera tells them apart by
  // colour (boxes are kraft-coloured unless --wood-boxes says otherwise).
  kFlushBoxes,
};

// "clean", "boxes", ... as on the command line.
const char* SceneKindName(SceneKind kind);

// Every kind, in declaration order.
std::vector<SceneKind> AllSceneKinds();

// Parses a kind's name; InvalidArgument lists the valid names.
StatusOr<SceneKind> ParseSceneKind(const std::string& name);

// How far a worn scene's pallet departs from its model's drawing; each figure
// is drawn uniformly per scene. The defaults span what real S3000 scans of
// EUR pallets showed: the rows behind the front face 3-9 cm deeper than
// drawn, the blocks across the face a few percent wider apart, blocks up to
// a third narrower and shallower (worn and chamfered), now and then a block
// behind the front row missing.
struct PalletWear {
  // Offset of each row behind the front, as a share of its depth from the
  // front row: uniform in [min_row_offset_fraction, max_row_offset_fraction].
  double min_row_offset_fraction = -0.02;
  double max_row_offset_fraction = 0.09;
  // Block centres across the face at y * (1 + s), s uniform in
  // [min_width_scale, max_width_scale].
  double min_width_scale = -0.02;
  double max_width_scale = 0.06;
  // Each block narrower (and, behind the front row, shallower) by up to this
  // share, about its centre.
  double max_block_shrink = 0.3;
  // Chance that one block behind the front row is missing.
  double missing_block_probability = 0.2;
  // Each block behind the front row off its row's place by up to this much
  // along x and across, uniformly (real blocks are nailed by hand: on the
  // real scans single blocks stood a centimetre or two off their row).
  double max_block_offset = 0.015;
  // Chance that the scan plane cuts the boards joining the blocks of each
  // outer column (bottom or stringer boards: real scans show them as lines
  // from block to block, seen through the fork pockets).
  double column_board_probability = 0.5;
};

// How scenes are drawn. Distances in metres, angles in radians. Ranges are
// [min, max] pairs sampled uniformly.
struct SceneGeneratorOptions {
  // The pallet type; unset means the built-in "euro".
  std::optional<PalletModel> model;
  // The scanner the scene is made for: the pallet must lie in its field of view.
  ScannerSpec scanner = SickS3000();

  // Distance from the sensor to the target's pallet-frame origin (the centre
  // of its front face) and the bearing of that origin.
  double min_range = 1.5;
  double max_range = 4.5;
  double max_bearing = DegToRad(45.0);
  // Heading of the pallet's x axis relative to the line of sight: 0 is the
  // front face squarely towards the sensor.
  double max_relative_yaw = DegToRad(60.0);
  // Frontal scenes: heading about the sensor's x axis.
  double frontal_max_yaw = DegToRad(3.0);
  // Side-on scenes: the pallet's x axis this far at most from square to the
  // line of sight. Half of the real warehouse scans labelled "no pallet" in
  // the public PDT set showed a EUR pallet along its 1.2 m side; the 0.8 m
  // front the forks enter is then edge-on and must not be reported.
  double side_on_max_deviation = DegToRad(12.0);
  // Long-side scenes: the long face's centre at a range and bearing drawn as
  // above, its normal this far at most from the line of sight. The face in
  // view is the entry face squarest to the line of sight: here the long one,
  // the short faces being 65 deg or more from it.
  double long_side_max_yaw = DegToRad(25.0);
  // Closed-side scenes likewise, within this: the short faces then lie 80
  // deg or more from the line of sight, beyond what an acceptance test takes
  // for a face in view (LocalizerOptions' max_front_incidence_deg, 75), so
  // no entry face is in view.
  double closed_side_max_yaw = DegToRad(10.0);

  // The approach corridor (core/planning/approach_corridor.h): what the truck
  // sweeps on its final straight before the entry face. Scenes whose pallet
  // is to be picked keep it free of obstacles.
  TruckDimensions truck;
  DockingGoalOptions docking;
  // Corridor scenes: one pipe (radius as pipes below) or box (sides 8-40 cm)
  // wholly between corridor_min_distance and the corridor's end before the
  // entry face; for kCorridorBlocked across the corridor within the truck's
  // width, for kCorridorClear beside it, its nearest point
  // corridor_clear_margin to corridor_clear_margin + corridor_clear_max_offset
  // beyond the truck's half width. In the corridor it leaves the beams to the
  // entry face's blocks free, so the pallet stays recognisable; beside it the
  // beams to the whole face, as in the other kinds.
  double corridor_min_distance = 0.65;
  double corridor_clear_margin = 0.10;
  double corridor_clear_max_offset = 0.40;

  // Whether the scene comes with a prior; without it the localizer detects.
  bool give_prior = true;
  // Prior = truth + a position error uniform in a disc of this radius and a
  // heading error uniform in +- prior_heading_error.
  double prior_position_error = 0.5;
  double prior_heading_error = 0.6;
  // The search window handed to the localizer with the prior.
  SearchWindow search;

  // Boxes: gap between a box and the pallet's footprint.
  double box_min_gap = 0.05;
  double box_max_gap = 0.60;
  // Pipes: radius and gap to the pallet's footprint.
  double pipe_min_radius = 0.03;
  double pipe_max_radius = 0.10;
  double pipe_min_gap = 0.05;
  double pipe_max_gap = 0.60;
  // Wall: gap behind the back face, tilt from parallel, length.
  double wall_min_gap = 0.05;
  double wall_max_gap = 0.50;
  double wall_max_tilt = DegToRad(10.0);
  double wall_min_length = 3.0;
  double wall_max_length = 8.0;
  // Worn scenes: how far their pallet departs from the model.
  PalletWear wear;
  // Adjacent pallet: gap between the two footprints, heading difference.
  double adjacent_min_gap = 0.05;
  double adjacent_max_gap = 0.40;
  double adjacent_max_yaw = DegToRad(3.0);

  // Checks every field; the message names the first bad one.
  bool IsValid(std::string* error) const;
};

// A generated scene and what a localizer should find in it.
struct GeneratedScene {
  SceneKind kind = SceneKind::kClean;
  Scene scene;
  // What a localizer should say of the scene: kPickable, kBlocked
  // (kBlocked, kCorridorBlocked), kNoEntryInView (kClosedSide, kSideOn with
  // a two-way model) or kNothingFound (kEmpty).
  LocalizeVerdict verdict = LocalizeVerdict::kPickable;
  // The pallet's short-face pose the localizer must report pickable
  // (docs/formats.md: the canonical pose, front face nearer the sensor): set
  // when the verdict is kPickable at the short face, i.e. not for kEmpty,
  // kSideOn, kBlocked, kLongSide, kClosedSide nor kCorridorBlocked.
  std::optional<Pose2d> target;
  // The entry face in view of the first pallet and its entry pose: the pose a
  // localizer reports (PalletModel::EntryFrame composed with the pallet's
  // pose; of a symmetric model's two faces of that kind, the one nearer the
  // sensor). Set for kPickable and kBlocked verdicts; equal to `target` at
  // the short face.
  std::optional<EntryFace> entry_face;
  std::optional<Pose2d> entry_pose;
  // Canonical model-frame poses (origin at the short front face's centre) of
  // every pallet in the scene, the target first.
  std::vector<Pose2d> pallets;
  // The prior handed to the localizer (unset if options.give_prior is off),
  // and the search window around it: drawn about the entry pose when there is
  // one (the pose a localizer reports), else about the first pallet's pose;
  // that pose lies inside the window.
  std::optional<Pose2d> prior;
  SearchWindow search;
};

// Whether scenes of `kind` can show `model`: kLongSide needs a model entered
// from its long side (four-way), kClosedSide one that is not (two-way);
// InvalidArgument naming the kind and the model otherwise.
Status CheckModelForKind(SceneKind kind, const PalletModel& model);

// Draws a scene of `kind` from `seed`: the same seed and options give the same
// scene (random draws as in SimulateScans). The target is drawn first, so
// every kind but kFrontal puts it at the same pose for one seed (unless a
// first layout had to be redrawn), and kinds compare like with like. The
// sensor is at the origin looking along +x.
// Obstacles never overlap a pallet nor stand between its front face and the
// sensor, nor, but in the blocked kinds, in its approach corridor; they may
// shadow its sides. Errors: InvalidArgument for bad options,
// FailedPrecondition when the options leave no room to place the scene.
// InvalidArgument too when the kind cannot show the model (CheckModelForKind).
// Scan noise should use another stream, e.g. Rng::Derive(seed, 1).
StatusOr<GeneratedScene> GenerateScene(SceneKind kind, std::uint64_t seed,
                                       const SceneGeneratorOptions& options = {});

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_SIM_SCENE_GENERATOR_H_
