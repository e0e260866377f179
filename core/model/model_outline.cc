#include "core/model/model_outline.h"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace palletdock {

std::vector<BlockOutline> ModelOutline(const PalletModel& model, const Pose2d& pose) {
  std::vector<BlockOutline> outline;
  outline.reserve(model.blocks().size());
  for (const PalletBlock& k : model.blocks()) {
    const double hx = 0.5 * k.depth, hy = 0.5 * k.width;
    outline.push_back({pose.Transform({k.x - hx, k.y - hy}), pose.Transform({k.x + hx, k.y - hy}),
                       pose.Transform({k.x + hx, k.y + hy}), pose.Transform({k.x - hx, k.y + hy})});
  }
  return outline;
}

CovarianceEllipse PositionEllipse(const Eigen::Matrix2d& covariance, double sigmas) {
  if (!covariance.allFinite() || covariance.isZero()) return {};
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(covariance);
  const Eigen::Vector2d values = eig.eigenvalues().cwiseMax(0.0);  // ascending
  const Eigen::Vector2d axis = eig.eigenvectors().col(1);
  return {sigmas * std::sqrt(values(1)), sigmas * std::sqrt(values(0)),
          std::atan2(axis.y(), axis.x())};
}

}  // namespace palletdock
