#include "core/vision/vision_localization.h"

#include <cmath>
#include <utility>
#include <vector>

#include "core/geometry/angle.h"

namespace palletdock {
namespace {

// The colour filter with a veto: when it would remove more than the allowed
// share of the search region's returns it keeps them all instead, so a
// colour model that does not know the pallet costs one fusion, not a
// second search. One per localization (it records what it decided).
class GuardedFilter : public PointFilter {
 public:
  GuardedFilter(std::shared_ptr<const ColourPointFilter> filter, double max_removed_share)
      : filter_(std::move(filter)), max_removed_share_(max_removed_share) {}

  StatusOr<std::vector<bool>> KeepBeams(const AveragedScan& scan) const override {
    StatusOr<FusionReport> report = filter_->Fuse(scan);
    if (!report.ok()) return report.status();
    removed_ = report->points_removed;
    in_region_ = report->points_in_region;
    if (removed_ > 0 && removed_ > max_removed_share_ * in_region_) {
      vetoed_ = true;
      return std::vector<bool>(report->keep.size(), true);
    }
    return std::move(report->keep);
  }

  bool vetoed() const { return vetoed_; }
  int removed() const { return removed_; }
  int in_region() const { return in_region_; }

 private:
  std::shared_ptr<const ColourPointFilter> filter_;
  double max_removed_share_;
  mutable bool vetoed_ = false;
  mutable int removed_ = 0;
  mutable int in_region_ = 0;
};

// Two answers this close are the same pallet.
constexpr double kSamePosition = 0.03;
constexpr double kSameHeading = 0.026;  // 1.5 deg

}  // namespace

bool VisionFallbackOptions::IsValid(std::string* error) const {
  if (!(std::isfinite(max_removed_share) && max_removed_share > 0.0 && max_removed_share <= 1.0)) {
    if (error) *error = "max_removed_share: must be in (0, 1]";
    return false;
  }
  if (!(std::isfinite(min_pallet_coloured_share) && min_pallet_coloured_share >= 0.0 &&
        min_pallet_coloured_share <= 1.0)) {
    if (error) *error = "min_pallet_coloured_share: must be in [0, 1]";
    return false;
  }
  return true;
}

namespace {

// Why LIDAR alone's answer `alone` replaces the one found with the filter's
// help (`with`); empty when the latter stands. Both answers are judged by
// the image: a pallet found with the filter's help must have the model's
// colour, or the filter chose its points on colours that are not this
// pallet's.
std::string FallbackReason(const LocalizeResult& with, const LocalizeResult& alone,
                           const ColourPointFilter& filter, const PalletModel& model,
                           const LocalizeRequest& request, const VisionFallbackOptions& options) {
  const bool with_vision = with.accepted && !with.pallets.empty();
  if (!with_vision)
    return "with vision (" + std::to_string(with.diagnostics.points_removed_by_filter) +
           " returns removed): " + (with.reason.empty() ? "no pallet accepted" : with.reason);
  const bool without_vision = alone.accepted && !alone.pallets.empty();
  const Pose2d& v = with.pallets.front().pose;
  const double share_v = filter.PalletColouredShare(model, v);
  const bool coloured_v = share_v < 0.0 || share_v >= options.min_pallet_coloured_share;
  auto percent = [](double share) {
    return std::to_string(static_cast<int>(std::lround(100.0 * share))) + " %";
  };
  const std::string uncoloured = "the pallet found with vision has the model's colour on only " +
                                 percent(share_v) + " of its blocks";
  if (!without_vision) return coloured_v ? "" : uncoloured;
  const Pose2d& l = alone.pallets.front().pose;
  const Pose2d lc = model.CanonicalPose(l), vc = model.CanonicalPose(v);
  const bool same = std::hypot(lc.x - vc.x, lc.y - vc.y) <= kSamePosition &&
                    std::abs(AngleDifference(lc.theta, vc.theta)) <= kSameHeading;
  const double share_l = filter.PalletColouredShare(model, l);
  const bool coloured_l = share_l < 0.0 || share_l >= options.min_pallet_coloured_share;
  // Two different pallet-coloured answers: the localizer's own rule for
  // several pallets, the one nearer the prior (LIDAR alone's when
  // detecting).
  const bool vision_nearer =
      request.prior && (v.Translation() - request.prior->Translation()).norm() <
                           (l.Translation() - request.prior->Translation()).norm();
  if (same || (coloured_v && (!coloured_l || vision_nearer))) return "";
  return !coloured_v ? uncoloured
                     : "LIDAR alone found another pallet-coloured pallet (" + percent(share_l) +
                           "), nearer the prior";
}

}  // namespace

StatusOr<LocalizeResult> LocalizeWithVision(const Localizer& localizer,
                                            const LocalizeRequest& request,
                                            const PalletModel& model,
                                            const std::shared_ptr<const ColourPointFilter>& filter,
                                            const VisionFallbackOptions& options,
                                            const CancelCheck& cancelled) {
  // The fallback's options and the localizer's are checked where the checked
  // request goes next.
  StatusOr<ValidatedLocalizeRequest> checked = ValidatedLocalizeRequest::Check(request);
  if (!checked.ok()) return checked.status();
  return LocalizeWithVision(localizer, *checked, model, filter, options, cancelled);
}

StatusOr<LocalizeResult> LocalizeWithVision(const Localizer& localizer,
                                            const ValidatedLocalizeRequest& request,
                                            const PalletModel& model,
                                            const std::shared_ptr<const ColourPointFilter>& filter,
                                            const VisionFallbackOptions& options,
                                            const CancelCheck& cancelled) {
  if (std::string error; !options.IsValid(&error))
    return Status::InvalidArgument("vision fallback: " + error);
  const ValidatedLocalizeRequest plain = request.WithPointFilter(nullptr);
  if (!filter) return localizer.Localize(plain, model, cancelled);

  auto guarded = std::make_shared<GuardedFilter>(filter, options.max_removed_share);
  const ValidatedLocalizeRequest filtered = plain.WithPointFilter(guarded);
  StatusOr<LocalizeResult> result = localizer.Localize(filtered, model, cancelled);
  if (!result.ok()) return result;
  if (guarded->vetoed()) {
    result->diagnostics.filter_use = FilterUse::kFallback;
    result->diagnostics.points_removed_by_filter = 0;
    result->diagnostics.filter_fallback_reason =
        "vision would have removed " + std::to_string(guarded->removed()) + " of the " +
        std::to_string(guarded->in_region()) + " returns in the search region";
    return result;
  }
  // Nothing removed: the filtered search was LIDAR alone's.
  if (result->diagnostics.points_removed_by_filter == 0) return result;
  const bool with_vision = result->accepted && !result->pallets.empty();
  if (!with_vision && !options.retry_without_filter) return result;
  StatusOr<LocalizeResult> alone = localizer.Localize(plain, model, cancelled);
  if (!alone.ok()) return alone;
  const double elapsed = result->diagnostics.elapsed_seconds + alone->diagnostics.elapsed_seconds;
  const std::string why = FallbackReason(*result, *alone, *filter, model, *request, options);
  if (why.empty()) {
    result->diagnostics.elapsed_seconds = elapsed;
    return result;
  }
  alone->diagnostics.filter_use = FilterUse::kFallback;
  alone->diagnostics.filter_fallback_reason = why;
  alone->diagnostics.elapsed_seconds = elapsed;
  return alone;
}

}  // namespace palletdock
