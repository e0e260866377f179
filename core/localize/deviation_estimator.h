#ifndef PALLETDOCK_CORE_LOCALIZE_DEVIATION_ESTIMATOR_H_
#define PALLETDOCK_CORE_LOCALIZE_DEVIATION_ESTIMATOR_H_

#include <vector>

#include "core/geometry/pose2d.h"
#include "core/localize/localizer_options.h"
#include "core/model/model_deviation.h"
#include "core/model/pallet_model.h"
#include "core/scan/scan_points.h"

namespace palletdock {

// How the pallet at `pose` departs from `model`, as `points` (LIDAR frame)
// show it: first the width scale that best explains the points near the
// front row's faces seen from the sensor (least sum of squared distances
// truncated at `match_distance`), then for each row behind it the offset
// within its bound that does so for that row, refined by the median
// residual of the points on the row's front faces. The block-size scale is
// not estimated here (the localizer tries it on near misses). A part whose
// deviation is below half the match distance keeps the model's figure.
// Each is searched within the bounds of `options`; a part seen by fewer
// than options.min_points points keeps the model's figure.
ModelDeviation EstimateDeviation(const PalletModel& model, const Pose2d& pose,
                                 const std::vector<ScanPoint>& points, double match_distance,
                                 const DeviationOptions& options);

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_LOCALIZE_DEVIATION_ESTIMATOR_H_
