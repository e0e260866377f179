#ifndef PALLETDOCK_CORE_LOCALIZE_LOCALIZER_H_
#define PALLETDOCK_CORE_LOCALIZE_LOCALIZER_H_

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/geometry/angle.h"
#include "core/geometry/pose2d.h"
#include "core/localize/localize_request.h"
#include "core/localize/localize_verdict.h"
#include "core/localize/localizer_options.h"
#include "core/localize/point_filter.h"
#include "core/model/model_deviation.h"
#include "core/model/pallet_model.h"
#include "core/scan/laser_scan.h"

namespace palletdock {

// Bytes of the distance field a localization on `model` builds (before
// building it: a server refuses models whose field would be too large).
size_t DistanceFieldBytes(const PalletModel& model);

// Whether a localization on `model` finds its distance field in the shared
// cache (DistanceFieldCache::Shared()) instead of building it.
bool DistanceFieldCached(const PalletModel& model);

struct LocalizedPallet {
  // The entry pose of `entry_face` in the LIDAR frame (docs/formats.md): the
  // face's centre, x into the pallet; canonical for symmetric models.
  Pose2d pose;
  EntryFace entry_face = EntryFace::kShort;
  // Covariance of (x, y, theta), from the least-squares fit at the optimum.
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  // Monte Carlo covariance, when UncertaintyOptions::monte_carlo is set.
  std::optional<Eigen::Matrix3d> monte_carlo_covariance;
  double match_ratio = 0.0;  // acceptance test: share of simulated points matched
  double energy = 0.0;       // eq. (1) at the pose
  int points_fitted = 0;     // scan points associated with the model in the fit
  // Weighted residual sum of squares per degree of freedom of the fit: about
  // 1 when the residuals are as large as the sensor model says.
  double variance_factor = 0.0;
  // How this pallet departs from its model, as the fit found it.
  ModelDeviation deviation;
  // Indices of the model's blocks the acceptance test matched.
  std::vector<int> blocks_matched;
};

// The candidate that came nearest to acceptance when none was accepted.
struct RejectedCandidate {
  Pose2d pose;  // the entry pose of `entry_face`, as LocalizedPallet::pose
  EntryFace entry_face = EntryFace::kShort;
  RejectionCode code = RejectionCode::kNoCandidate;
  // With kApproachBlocked: what stands in the corridor.
  std::optional<ApproachObstruction> obstruction;
  double match_ratio = 0.0;
  std::vector<int> blocks_matched;  // indices of the model's blocks matched
  ModelDeviation deviation;         // as LocalizedPallet::deviation
  std::string reason;               // why it was rejected
};

struct LocalizeDiagnostics {
  int beams = 0;  // beams per scan
  int scans = 0;
  int points = 0;                    // returned beams after averaging
  int points_removed_by_filter = 0;  // returns the point filter removed
  FilterUse filter_use = FilterUse::kOff;
  std::string filter_fallback_reason;  // why, when filter_use is kFallback
  int points_in_region = 0;            // points inside the search region
  int attempts = 0;                    // genetic searches run
  int generations = 0;                 // over all attempts
  long energy_evaluations = 0;
  int candidates_tested = 0;  // optima put to the acceptance test
  double elapsed_seconds = 0.0;
};

struct LocalizeResult {
  bool accepted = false;  // exactly when verdict is kPickable
  LocalizeVerdict verdict = LocalizeVerdict::kNothingFound;
  // Every accepted, non-overlapping pallet, best first. With a prior the
  // first is the accepted pallet nearest to it.
  std::vector<LocalizedPallet> pallets;
  std::string reason;  // why nothing was accepted (empty when accepted)
  // Set only when nothing was accepted: the best candidate tested.
  std::optional<RejectedCandidate> best_rejected;
  LocalizeDiagnostics diagnostics;
};

// Asked by a running localization between units of its search (each genetic
// generation, each local search, each candidate and search round) with the
// energy evaluations done so far; true stops it with a Cancelled status. It
// runs on the localizing thread: keep it cheap, e.g. an atomic flag that the
// thread waiting for the answer sets when its caller gives up.
using CancelCheck = std::function<bool(long energy_evaluations)>;

// Fits a pallet model to laser scans by the paper's method (docs/method.md): energy of
// eq. (1), real-coded genetic search with Nelder-Mead on the best children,
// a robust least-squares refinement that also yields the covariance (GUM),
// and the ray-cast acceptance test. Thread-safe: Localize() is const and
// keeps all state on the stack.
class Localizer {
 public:
  // Invalid `options` (see LocalizerOptions::IsValid) make every Localize()
  // return InvalidArgument naming the option; options_status() says so at once.
  explicit Localizer(const LocalizerOptions& options);

  // Ok, or InvalidArgument naming the first invalid option.
  Status options_status() const {
    return options_error_.empty() ? Status::Ok() : Status::InvalidArgument(options_error_);
  }

  const LocalizerOptions& options() const { return options_; }

  // Bad input gives an InvalidArgument status naming the field. Otherwise a
  // result, accepted or with the reason nothing was accepted. Deterministic
  // for a given options.seed, and the same whether or not `cancelled` is
  // given as long as it never says true; when it does, a Cancelled status.
  // The request is checked here (ValidateLocalizeRequest), for callers that
  // hold no ValidatedLocalizeRequest.
  StatusOr<LocalizeResult> Localize(const LocalizeRequest& request, const PalletModel& model,
                                    const CancelCheck& cancelled = nullptr) const;

  // The same for a request checked where it entered: its fields are not
  // checked again (an only_face the model lacks is still an error).
  StatusOr<LocalizeResult> Localize(const ValidatedLocalizeRequest& request,
                                    const PalletModel& model,
                                    const CancelCheck& cancelled = nullptr) const;

 private:
  // Localize on a request whose fields are valid.
  StatusOr<LocalizeResult> LocalizeChecked(const LocalizeRequest& request, const PalletModel& model,
                                           const CancelCheck& cancelled) const;

  LocalizerOptions options_;
  std::string options_error_;  // empty when the options are valid
};

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_LOCALIZE_LOCALIZER_H_
