#ifndef PALLETDOCK_CORE_LOCALIZE_ACCEPTANCE_CHECK_H_
#define PALLETDOCK_CORE_LOCALIZE_ACCEPTANCE_CHECK_H_

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "core/geometry/pose2d.h"
#include "core/localize/localize_verdict.h"
#include "core/localize/localizer_options.h"
#include "core/model/pallet_model.h"
#include "core/scan/scan_averaging.h"

namespace palletdock {

// A candidate turned down: the code to switch on, the words to show.
struct Rejection {
  RejectionCode code = RejectionCode::kNone;
  std::string message;
};

struct AcceptanceResult {
  bool accepted = false;
  double match_ratio = 0.0;  // matched / simulated
  int simulated_points = 0;  // beams that would hit the model at the pose, unhidden
  int occluded_points = 0;   // beams that would hit it but return nearer (hidden)
  int matched_points = 0;    // of those, with a real point within match_distance
  int see_through = 0;       // beams whose real return lies beyond the model
  int blocks_seen = 0;       // blocks with matched simulated points
  // Blocks behind the front row left out as missing or displaced on this
  // pallet: most beams towards them passed through.
  std::vector<int> missing_blocks;
  // Matched simulated points per block of the model.
  std::vector<int> matched_per_block;
  // Every simulated point that counted (LIDAR frame) and whether it matched.
  std::vector<Eigen::Vector2d> simulated;
  std::vector<bool> simulated_matched;
  // Beams the model lets through its openings whose real return lies in an
  // opening; counted as unmatched simulated points.
  int in_openings = 0;
  // Unmatched simulated points at a face's end whose beam passed the block:
  // left out (see AcceptanceOptions::edge_shrink).
  int edge_points = 0;
  // Mean offset from the simulated points to their coupled real points: the
  // paper's shift (docs/method.md) that moves a rejected pose towards the data.
  Eigen::Vector2d centroid_offset = Eigen::Vector2d::Zero();
  // The widest object in the approach corridor (any width), if any.
  std::optional<ApproachObstruction> obstruction;
  RejectionCode code = RejectionCode::kNone;  // why not accepted, kNone when accepted
  std::string reason;                         // the same in words

  // Indices of the blocks counted as seen (blocks_seen of them).
  std::vector<int> BlocksMatched() const;
};

// The paper's ray-cast acceptance test: a virtual scan of the model at `pose`
// with the real beam geometry, each simulated point coupled with the nearest
// real point; accepted when at least min_match_ratio of the couples are
// within match_distance (Fig. 3). Beams that pass through where the model
// says a block is count against the pose too; beams hidden by something
// nearer are left out, as long as most of the model stays in view.
AcceptanceResult TestAcceptance(const PalletModel& model, const Pose2d& pose,
                                const AveragedScan& scan, const AcceptanceOptions& options);

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_LOCALIZE_ACCEPTANCE_CHECK_H_
