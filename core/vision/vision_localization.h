#ifndef PALLETDOCK_CORE_VISION_VISION_LOCALIZATION_H_
#define PALLETDOCK_CORE_VISION_VISION_LOCALIZATION_H_

#include <memory>
#include <string>

#include "core/common/status.h"
#include "core/localize/localizer.h"
#include "core/model/pallet_model.h"
#include "core/vision/colour_point_filter.h"

namespace palletdock {

// When the camera's advice is overruled.
struct VisionFallbackOptions {
  // The filter removing more than this share of the returns inside the
  // search region means its colour model does not know this pallet (a
  // pallet of another look, other light): the fit then uses every return.
  double max_removed_share = 0.5;
  // When the search with the filter accepts nothing, search again without.
  bool retry_without_filter = true;
  // A pallet accepted with the filter's help must show the model's pallet
  // colour on at least this share of its blocks' pixels
  // (ColourPointFilter::PalletColouredShare); else the filter chose its
  // points on colours that are not this pallet's, and the answer is LIDAR
  // alone's.
  double min_pallet_coloured_share = 0.4;

  // Checks every field; the message names the first bad one.
  bool IsValid(std::string* error) const;
};

// Localizes with the colour filter, never worse than LIDAR alone:
//  - when the filter would remove most of the search region's returns, the
//    search uses every return instead (one search);
//  - otherwise, when it removed any, LIDAR alone runs too, and the image
//    judges: the filtered answer stands when LIDAR alone accepted nothing or
//    the same pallet, or when LIDAR alone's pallet does not have the model's
//    colour on its blocks (a box) while the filtered one does; of two
//    different pallet-coloured answers the one nearer the prior stands (the
//    localizer's own rule; LIDAR alone's when detecting). A filtered answer
//    that does not have the model's colour, or none at all, gives way to
//    LIDAR alone's.
// When LIDAR alone's answer is returned, diagnostics.filter_use says
// kFallback and filter_fallback_reason why; the result is then exactly
// LIDAR alone's (points_removed_by_filter 0), elapsed_seconds counting every
// search. Without `filter` this is localizer.Localize(request) (filter_use
// kOff); request.point_filter is ignored. Errors as Localizer::Localize.
// The request is checked here (ValidateLocalizeRequest), once for all the
// searches.
StatusOr<LocalizeResult> LocalizeWithVision(const Localizer& localizer,
                                            const LocalizeRequest& request,
                                            const PalletModel& model,
                                            const std::shared_ptr<const ColourPointFilter>& filter,
                                            const VisionFallbackOptions& options = {},
                                            const CancelCheck& cancelled = nullptr);

// The same for a request checked where it entered: not checked again.
StatusOr<LocalizeResult> LocalizeWithVision(const Localizer& localizer,
                                            const ValidatedLocalizeRequest& request,
                                            const PalletModel& model,
                                            const std::shared_ptr<const ColourPointFilter>& filter,
                                            const VisionFallbackOptions& options = {},
                                            const CancelCheck& cancelled = nullptr);

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_VISION_VISION_LOCALIZATION_H_
