#ifndef PALLETDOCK_CORE_LOCALIZE_POINT_FILTER_H_
#define PALLETDOCK_CORE_LOCALIZE_POINT_FILTER_H_

#include <vector>

#include "core/common/status.h"
#include "core/scan/scan_averaging.h"

namespace palletdock {

// Removes laser returns that do not belong to a pallet before the fit, from
// evidence the scans alone do not have (the paper's colour image). The
// localizer drops a removed beam from the fit, and the acceptance test takes
// what it would have shown of the model as unknown.
// How a point filter took part in a localization: none was given; its
// choice of points was used; or it was given but the answer is LIDAR
// alone's, because the filtered search failed or the filter removed most of
// the search region's points (core/vision/vision_localization.h).
enum class FilterUse { kOff, kApplied, kFallback };

// "off", "applied", "fallback" (the result JSON's `vision`).
inline const char* FilterUseName(FilterUse use) {
  return use == FilterUse::kApplied ? "applied" : use == FilterUse::kFallback ? "fallback" : "off";
}

class PointFilter {
 public:
  virtual ~PointFilter() = default;

  // For each beam of `scan`, whether to keep it (a vector of
  // scan.geometry.beam_count flags). Beams without a return may be either.
  // An error (e.g. an image that does not match the calibration) fails the
  // whole localization with that status.
  virtual StatusOr<std::vector<bool>> KeepBeams(const AveragedScan& scan) const = 0;
};

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_LOCALIZE_POINT_FILTER_H_
