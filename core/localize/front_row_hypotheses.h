#ifndef PALLETDOCK_CORE_LOCALIZE_FRONT_ROW_HYPOTHESES_H_
#define PALLETDOCK_CORE_LOCALIZE_FRONT_ROW_HYPOTHESES_H_

#include <vector>

#include "core/geometry/pose2d.h"
#include "core/model/pallet_model.h"
#include "core/scan/scan_points.h"

namespace palletdock {

// Poses proposed by the pattern of the model's front row in the scan: the
// scan is cut into clusters at depth jumps, and two block-sized clusters as
// far apart as two front-row blocks (within `tolerance`) put the front face
// on the line through them, facing the sensor.
//
// Why: in detection the genetic search competes over everything within the
// detection range, and long flat structures (walls, rack beams, a truck's
// side) have more energy than any pose of a real pallet whose rear rows are
// off its drawing, so the search converges on them. The front row, which
// the forks need, is the part of a real pallet nearest to its drawing and
// best seen; proposing poses from it gives the search's candidates a start
// in the pallet's basin whatever else the scan holds. They are candidates
// only: each still goes through the local search, the fit and the ray-cast
// acceptance test.
//
// At most `max_hypotheses`, best supported first (the number of front-row
// blocks with a cluster where the pose puts them). `points` in beam order.
std::vector<Pose2d> FrontRowHypotheses(const PalletModel& model,
                                       const std::vector<ScanPoint>& points, double angle_increment,
                                       double tolerance, int max_hypotheses);

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_LOCALIZE_FRONT_ROW_HYPOTHESES_H_
