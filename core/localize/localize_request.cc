#include "core/localize/localize_request.h"

#include <cmath>

namespace palletdock {
namespace {

// Farthest a prior may be from the sensor; beyond it no scanner sees a pallet.
constexpr double kMaxPriorDistance = 100.0;
constexpr double kMaxSearchRadius = 20.0;

}  // namespace

Status ValidateLocalizeRequest(const LocalizeRequest& request) {
  PALLETDOCK_RETURN_IF_ERROR(ValidateScanSet(request.scans));
  return ValidatePriorAndSearch(request.prior, request.search);
}

Status ValidatePriorAndSearch(const std::optional<Pose2d>& prior, const SearchWindow& search) {
  if (prior) {
    const Pose2d& p = *prior;
    if (!std::isfinite(p.x) || std::abs(p.x) > kMaxPriorDistance)
      return Status::InvalidArgument("prior.x: must be finite and within 100 m of the sensor");
    if (!std::isfinite(p.y) || std::abs(p.y) > kMaxPriorDistance)
      return Status::InvalidArgument("prior.y: must be finite and within 100 m of the sensor");
    if (!std::isfinite(p.theta)) return Status::InvalidArgument("prior.theta: must be finite");
  }
  if (!std::isfinite(search.radius) || search.radius <= 0.0 || search.radius > kMaxSearchRadius)
    return Status::InvalidArgument("search.radius: must be in (0, 20] m");
  if (!std::isfinite(search.angle) || search.angle <= 0.0 || search.angle > kPi + 1e-9)
    return Status::InvalidArgument("search.angle: must be in (0, pi] rad");
  return Status::Ok();
}

StatusOr<ValidatedLocalizeRequest> ValidatedLocalizeRequest::Check(LocalizeRequest request) {
  PALLETDOCK_RETURN_IF_ERROR(ValidateLocalizeRequest(request));
  return ValidatedLocalizeRequest(std::move(request));
}

ValidatedLocalizeRequest ValidatedLocalizeRequest::WithPointFilter(
    std::shared_ptr<const PointFilter> filter) const {
  ValidatedLocalizeRequest copy = *this;
  copy.request_.point_filter = std::move(filter);
  return copy;
}

}  // namespace palletdock
