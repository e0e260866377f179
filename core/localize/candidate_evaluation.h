#ifndef PALLETDOCK_CORE_LOCALIZE_CANDIDATE_EVALUATION_H_
#define PALLETDOCK_CORE_LOCALIZE_CANDIDATE_EVALUATION_H_

#include <vector>

#include "core/geometry/pose2d.h"
#include "core/localize/acceptance_check.h"
#include "core/localize/localizer_options.h"
#include "core/localize/pose_refinement.h"
#include "core/model/model_deviation.h"
#include "core/model/pallet_model.h"
#include "core/scan/scan_averaging.h"
#include "core/scan/scan_points.h"

namespace palletdock {

// What one candidate pose came to, before the run decides what it means for
// the answer (in the window or not, clean or doubtful).
enum class CandidateOutcome {
  kFarFromAcceptance,  // rejected by the test at the start: not worth a fit
  kRejected,           // fitted, and rejected by the acceptance test
  kPassed,             // fitted, and passed the acceptance test
};

struct CandidateEvaluation {
  CandidateOutcome outcome = CandidateOutcome::kFarFromAcceptance;
  Pose2d pose;                  // the fitted pose (the start when not fitted)
  PoseFit fit;                  // empty when not fitted
  AcceptanceResult acceptance;  // of `pose`, with the model as `deviation` has it
  ModelDeviation deviation;     // the real pallet's rows and blocks as the points put them
};

// Tests one candidate pose of the model against the scan: the model's
// deviation where the points put it, the acceptance test, the fit, and for a
// near miss the refits that real scans needed. It holds no state of the
// search: the run decides what an outcome means for the answer.
class CandidateEvaluator {
 public:
  // All arguments must outlive the evaluator.
  CandidateEvaluator(const PalletModel& model, const LocalizerOptions& options,
                     const AveragedScan& scan, const std::vector<ScanPoint>& points);

  // `start` is the candidate's pose after its local minimisation.
  CandidateEvaluation Evaluate(const Pose2d& start) const;

  // The model the fit holds the pallet to: its rows as `deviation` has them.
  PalletModel RowModel(const ModelDeviation& deviation) const;

 private:
  // A candidate fitted from `start` with the model as `deviation` has it.
  CandidateEvaluation FitWithDeviation(const Pose2d& start, const ModelDeviation& deviation) const;
  bool NearMiss(const CandidateEvaluation& candidate) const;
  void RefitFrom(const Pose2d& start, CandidateEvaluation* candidate) const;
  void TryTurnedStarts(CandidateEvaluation* candidate) const;
  void TrySidewaysStarts(CandidateEvaluation* candidate) const;
  void TryShrunkBlocks(const Pose2d& pose, ModelDeviation* deviation, PalletModel* seen_model,
                       AcceptanceResult* acceptance) const;

  const PalletModel& model_;
  const LocalizerOptions& options_;
  const AveragedScan& scan_;
  const std::vector<ScanPoint>& points_;
};

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_LOCALIZE_CANDIDATE_EVALUATION_H_
