#ifndef PALLETDOCK_CORE_LOCALIZE_LOCALIZE_REQUEST_H_
#define PALLETDOCK_CORE_LOCALIZE_LOCALIZE_REQUEST_H_

#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "core/common/status.h"
#include "core/geometry/angle.h"
#include "core/geometry/pose2d.h"
#include "core/localize/point_filter.h"
#include "core/model/entry_face.h"
#include "core/scan/laser_scan.h"

namespace palletdock {

// Where to look for the pallet around a prior (docs/formats.md defaults).
struct SearchWindow {
  double radius = 1.0;     // metres around the prior position
  double angle = kPi / 2;  // radians either side of the prior heading
};

struct LocalizeRequest {
  // One or more scans from a standing truck, averaged beam by beam.
  std::vector<LaserScan> scans;
  // The expected pallet pose in the LIDAR frame: the entry pose (docs/formats.md)
  // of the face the caller expects to enter, any of the model's. Without it: detection.
  std::optional<Pose2d> prior;
  SearchWindow search;
  // When set, only this entry face is searched for; it must be one of the model's.
  std::optional<EntryFace> only_face;
  // Optional: removes returns that are not the pallet's (vision, docs/method.md).
  std::shared_ptr<const PointFilter> point_filter;
};

// Checks every field of the request; errors name the field
// ("scans[1].ranges: ...", "prior.theta: ...", "search.radius: ...").
Status ValidateLocalizeRequest(const LocalizeRequest& request);

// The prior and search window part of ValidateLocalizeRequest, for callers
// that get the scans later (a Dock stream's start).
Status ValidatePriorAndSearch(const std::optional<Pose2d>& prior, const SearchWindow& search);

// A request that ValidateLocalizeRequest has passed. Only Check makes one, so
// what takes it (Localizer::Localize, LocalizeWithVision) runs on it without
// checking its fields again: a request is checked once, where it enters (a
// server's conversion of a call, the reading of a request file).
class ValidatedLocalizeRequest {
 public:
  // The request, or ValidateLocalizeRequest's error.
  static StatusOr<ValidatedLocalizeRequest> Check(LocalizeRequest request);

  const LocalizeRequest& operator*() const { return request_; }
  const LocalizeRequest* operator->() const { return &request_; }

  // The same request with another point filter (none: nullptr). The filter
  // is not a field Check checks: a filter's errors come from the filter.
  ValidatedLocalizeRequest WithPointFilter(std::shared_ptr<const PointFilter> filter) const;

 private:
  explicit ValidatedLocalizeRequest(LocalizeRequest request) : request_(std::move(request)) {}

  LocalizeRequest request_;
};

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_LOCALIZE_LOCALIZE_REQUEST_H_
