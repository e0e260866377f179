#ifndef PALLETDOCK_CORE_LOCALIZE_POSE_REFINEMENT_H_
#define PALLETDOCK_CORE_LOCALIZE_POSE_REFINEMENT_H_

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <vector>

#include "core/common/random.h"
#include "core/geometry/pose2d.h"
#include "core/localize/localizer_options.h"
#include "core/model/pallet_model.h"
#include "core/scan/laser_scan.h"
#include "core/scan/scan_points.h"

namespace palletdock {

struct PoseFit {
  Pose2d pose;
  // Covariance of (x, y, theta) from the Jacobian at the optimum (GUM's law of
  // propagation of uncertainty), scaled up by the a-posteriori variance
  // factor when the residuals are larger than the sensor model says.
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  bool covariance_ok = false;
  int points_fitted = 0;
  double variance_factor = 1.0;  // weighted residual sum of squares / dof
};

// Robust least squares (Ceres, Huber loss) of two kinds of observation:
// - the distances from the points near the model to the visible face each
//   lies on, weighted by each distance's standard uncertainty (a range error
//   dr moves a point by dr * |cos(incidence)| across its face);
// - the face ends seen as depth edges: the end lies between the last beam on
//   the face and the next one, uniformly, so its bearing is observed with the
//   standard uncertainty increment / sqrt(12). Without these a pallet seen
//   square-on (the paper's case C) would have no information along its front face.
class PoseRefinement {
 public:
  PoseRefinement(const PalletModel& model, const RefinementOptions& options,
                 const BeamGeometry& geometry);

  // `edge_jitter`, when given, draws each face end's observed bearing
  // uniformly within its beam gap instead of taking the gap's middle (the
  // Monte Carlo propagation of that input's distribution).
  PoseFit Fit(const std::vector<ScanPoint>& points, const Pose2d& initial,
              Rng* edge_jitter = nullptr) const;

  // GUM Supplement 1: the covariance of `samples` fits of the points with
  // their ranges perturbed by their own standard uncertainty and the face
  // ends' bearings drawn within their beam gaps, from `fit`. `stop`, when
  // given, is asked between fits (thousands of samples take seconds);
  // nullopt when it said stop.
  std::optional<Eigen::Matrix3d> MonteCarloCovariance(
      const std::vector<ScanPoint>& points, const PoseFit& fit, int samples, Rng& rng,
      const std::function<bool()>& stop = nullptr) const;

 private:
  const PalletModel& model_;
  RefinementOptions options_;
  BeamGeometry geometry_;
  // Per block: the uncertainty of where it stands against the model
  // (RefinementOptions::block_position_sigma; 0 on the front row).
  std::vector<double> placement_sigma_;
};

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_LOCALIZE_POSE_REFINEMENT_H_
