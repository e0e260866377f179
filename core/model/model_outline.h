#ifndef PALLETDOCK_CORE_MODEL_MODEL_OUTLINE_H_
#define PALLETDOCK_CORE_MODEL_MODEL_OUTLINE_H_

#include <Eigen/Core>
#include <array>
#include <vector>

#include "core/geometry/pose2d.h"
#include "core/model/pallet_model.h"

namespace palletdock {

// The corners of one block's footprint in the parent frame, counter-clockwise.
using BlockOutline = std::array<Eigen::Vector2d, 4>;

// Every block of `model` placed by `pose` (the pallet frame in the parent
// frame): what a drawing of a fit shows. `palletctl localize --plot` and the
// server's fleet page both draw these, so a fit looks the same in both.
std::vector<BlockOutline> ModelOutline(const PalletModel& model, const Pose2d& pose);

// The `sigmas`-sigma ellipse of a 2-D position covariance: semi-axes in the
// covariance's unit (m) and the major axis' direction (rad, in the parent
// frame). Zero axes for a zero or non-finite covariance.
struct CovarianceEllipse {
  double major = 0.0;
  double minor = 0.0;
  double angle = 0.0;
};
CovarianceEllipse PositionEllipse(const Eigen::Matrix2d& covariance, double sigmas);

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_MODEL_MODEL_OUTLINE_H_
