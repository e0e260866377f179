#include "core/localize/candidate_evaluation.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "core/geometry/angle.h"
#include "core/localize/deviation_estimator.h"

namespace palletdock {
namespace {

// Only a rejection by a measure that a pose a centimetre or two off moves
// continuously (the share of predicted returns found, a return at the
// corridor's edge) is worth the refits, each a full fit. A block or a row
// that matched nothing, or a face seen from the wrong side, is what the
// pallet (or the clutter taken for one) is, not where it was put.
bool RefitCanChange(RejectionCode code) {
  return code == RejectionCode::kLowMatchRatio || code == RejectionCode::kApproachBlocked;
}

}  // namespace

CandidateEvaluator::CandidateEvaluator(const PalletModel& model, const LocalizerOptions& options,
                                       const AveragedScan& scan,
                                       const std::vector<ScanPoint>& points)
    : model_(model), options_(options), scan_(scan), points_(points) {}

CandidateEvaluation CandidateEvaluator::Evaluate(const Pose2d& start) const {
  // The real pallet's rows where this pose's points put them, within their
  // bounds; the test and the fit then hold the real pallet to the model it
  // actually is.
  const ModelDeviation deviation = EstimateDeviation(
      model_, start, points_, options_.acceptance.match_distance, options_.deviation);
  const StatusOr<PalletModel> offset_model = WithDeviation(model_, deviation);
  const PalletModel& seen_model = offset_model.ok() ? *offset_model : model_;
  // The fit moves a right pose by millimetres only, so a pose far from
  // acceptance before it is not worth fitting.
  AcceptanceResult before = TestAcceptance(seen_model, start, scan_, options_.acceptance);
  if (!before.accepted && before.match_ratio < options_.candidates.min_ratio_to_fit *
                                                   options_.acceptance.min_match_ratio) {
    CandidateEvaluation far;
    far.outcome = CandidateOutcome::kFarFromAcceptance;
    far.pose = start;
    far.acceptance = std::move(before);
    far.deviation = deviation;
    return far;
  }
  CandidateEvaluation c = FitWithDeviation(start, deviation);
  // The deviation was estimated at the search's pose, found with the
  // drawing's geometry; a near miss is estimated again at its fitted pose
  // and fitted once more (on real scans a pose 2 cm off put the width scale
  // at its bound and the match ratio below the gate).
  if (NearMiss(c)) RefitFrom(c.pose, &c);
  TryTurnedStarts(&c);
  TrySidewaysStarts(&c);
  c.outcome = c.acceptance.accepted ? CandidateOutcome::kPassed : CandidateOutcome::kRejected;
  return c;
}

// Real blocks are often smaller than drawn (worn, chamfered, a smaller
// section): a near miss is tested again with the blocks shrunk, within the
// bound, the nearest size that passes kept.
void CandidateEvaluator::TryShrunkBlocks(const Pose2d& pose, ModelDeviation* deviation,
                                         PalletModel* seen_model,
                                         AcceptanceResult* acceptance) const {
  const double near_miss =
      options_.candidates.min_ratio_to_fit * options_.acceptance.min_match_ratio;
  const double step = options_.candidates.block_shrink_step;
  for (double shrink = step;
       !acceptance->accepted && acceptance->match_ratio >= near_miss &&
       options_.deviation.enabled && shrink <= options_.deviation.max_block_shrink + 1e-9;
       shrink += step) {
    ModelDeviation smaller = *deviation;
    smaller.block_scale = -shrink;
    StatusOr<PalletModel> shrunk = WithDeviation(model_, smaller);
    if (!shrunk.ok()) break;
    AcceptanceResult retest = TestAcceptance(*shrunk, pose, scan_, options_.acceptance);
    if (!retest.accepted) continue;
    *deviation = smaller;
    *seen_model = *shrunk;
    *acceptance = retest;
  }
}

// The model the fit holds the pallet to: its rows as `deviation` has them.
// Single blocks off their row are a nuisance of the test only, where
// noise-level offsets cost nothing; in the fit they would move the pose by
// the noise they were estimated from.
PalletModel CandidateEvaluator::RowModel(const ModelDeviation& deviation) const {
  ModelDeviation rows_only = deviation;
  rows_only.block_dx.clear();
  rows_only.block_dy.clear();
  StatusOr<PalletModel> row_model = WithDeviation(model_, rows_only);
  return row_model.ok() ? std::move(row_model).value() : model_;
}

CandidateEvaluation CandidateEvaluator::FitWithDeviation(const Pose2d& start,
                                                         const ModelDeviation& deviation) const {
  CandidateEvaluation c;
  c.deviation = deviation;
  const StatusOr<PalletModel> offset_model = WithDeviation(model_, deviation);
  PalletModel seen_model = offset_model.ok() ? *offset_model : model_;
  const PalletModel row_model = RowModel(deviation);
  const PoseRefinement refinement(row_model, options_.refinement, scan_.geometry,
                                  &options_.deviation, &deviation);
  c.fit = refinement.Fit(points_, start);
  c.pose = c.fit.points_fitted > 0 ? c.fit.pose : start;
  c.acceptance = TestAcceptance(seen_model, c.pose, scan_, options_.acceptance);
  TryShrunkBlocks(c.pose, &c.deviation, &seen_model, &c.acceptance);
  return c;
}

// On real scans a pallet's search optimum lay 3 deg off the heading its
// fit needed, and the fit from there settled in the wrong basin with the
// match ratio a few points short: a near miss gets two more starts.
void CandidateEvaluator::TryTurnedStarts(CandidateEvaluation* candidate) const {
  if (!NearMiss(*candidate)) return;
  const Pose2d from = candidate->pose;
  const double turn = DegToRad(options_.candidates.turned_start_deg);
  for (const double t : {-turn, turn}) {
    RefitFrom({from.x, from.y, NormalizeAngle(from.theta + t)}, candidate);
    if (candidate->acceptance.accepted) return;
  }
}

// A candidate that passed only with its blocks shrunk by a share s was
// fitted with the drawing's widths to blocks narrower than drawn: the fit
// can hold it anywhere a full-width block still covers the narrower one it
// sees, up to s times a front block's half width to either side of the
// real pallet. On real scans the 4-frame answer of a pallet stood 18-27 mm
// beside its single frames, which matched full-width blocks at 0.92 where
// it matched shrunk ones at 0.80. Two more fits start that far to either
// side; a pass that finds more of the returns it predicts is kept.
void CandidateEvaluator::TrySidewaysStarts(CandidateEvaluation* candidate) const {
  if (!candidate->acceptance.accepted || !(candidate->deviation.block_scale < 0.0)) return;
  const std::vector<BlockRow> rows = BlockRows(model_);
  if (rows.empty() || rows.front().blocks.empty()) return;
  double half_width = 0.0;
  for (const int b : rows.front().blocks)
    half_width = std::max(half_width, 0.5 * model_.blocks()[b].width);
  const double shift = -candidate->deviation.block_scale * half_width;
  const Pose2d from = candidate->pose;
  const Eigen::Vector2d across(-std::sin(from.theta), std::cos(from.theta));
  for (const double side : {-1.0, 1.0}) {
    const Eigen::Vector2d at = from.Translation() + side * shift * across;
    const Pose2d start{at.x(), at.y(), from.theta};
    const ModelDeviation deviation = EstimateDeviation(
        model_, start, points_, options_.acceptance.match_distance, options_.deviation);
    CandidateEvaluation other = FitWithDeviation(start, deviation);
    if (other.acceptance.accepted &&
        other.acceptance.match_ratio > candidate->acceptance.match_ratio)
      *candidate = std::move(other);
  }
}

bool CandidateEvaluator::NearMiss(const CandidateEvaluation& candidate) const {
  return !candidate.acceptance.accepted && RefitCanChange(candidate.acceptance.code) &&
         candidate.acceptance.match_ratio >=
             options_.candidates.near_miss_ratio * options_.acceptance.min_match_ratio &&
         options_.deviation.enabled;
}

// The deviation estimated again at `start`, and the candidate fitted from
// there; it replaces `candidate` when accepted or better matched.
void CandidateEvaluator::RefitFrom(const Pose2d& start, CandidateEvaluation* candidate) const {
  const ModelDeviation deviation = EstimateDeviation(
      model_, start, points_, options_.acceptance.match_distance, options_.deviation);
  CandidateEvaluation other = FitWithDeviation(start, deviation);
  if (other.acceptance.accepted || other.acceptance.match_ratio > candidate->acceptance.match_ratio)
    *candidate = std::move(other);
}

}  // namespace palletdock
