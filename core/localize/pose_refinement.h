#ifndef PALLETDOCK_CORE_LOCALIZE_POSE_REFINEMENT_H_
#define PALLETDOCK_CORE_LOCALIZE_POSE_REFINEMENT_H_

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <vector>

#include "core/common/random.h"
#include "core/geometry/pose2d.h"
#include "core/localize/localizer_options.h"
#include "core/model/model_deviation.h"
#include "core/model/pallet_model.h"
#include "core/scan/laser_scan.h"
#include "core/scan/scan_points.h"

namespace palletdock {

// The pallet's geometry deviations the covariance marginalises (see
// PoseRefinement), as parameters of the linearised joint problem: per
// block, the index of its row's offset, of its own (dx, dy) and its drawing
// y (the width scale moves it by y per unit scale); -1 where it has none.
struct DeviationPrior {
  int width_index = -1;
  std::vector<int> row_index;
  std::vector<int> block_index;  // dx at the index, dy at the next
  std::vector<double> block_y;
  std::vector<int> half_width_index;
  Eigen::VectorXd sigma;   // prior standard uncertainty of each parameter
  Eigen::VectorXd offset;  // the fitted model's departure from the drawing there
  Eigen::VectorXd lower;   // bounds of each deviation from the drawing
  Eigen::VectorXd upper;

  int Size() const { return static_cast<int>(sigma.size()); }
};

struct PoseFit {
  Pose2d pose;
  // Covariance of (x, y, theta) from the Jacobian at the optimum (GUM's law of
  // propagation of uncertainty), the pallet's geometry deviations
  // marginalised when the refinement was given their bounds, scaled up by
  // the a-posteriori variance factor when the residuals are larger than the
  // sensor model says.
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
// With `deviation_bounds` given (and RefinementOptions::marginalize_deviations),
// the fit with the model held as given is followed by the joint fit of the
// pose and the geometry the model was estimated with: the width scale and
// the row offsets with priors uniform over their bounds (standard
// uncertainty bound / sqrt(3)), each block's half width with one uniform
// over max_block_shrink of it, each block behind the front row within
// block_position_sigma of its row; all centred on the drawing, `estimate`
// saying where the model fitted stands off it. Gauss-Newton steps on the
// linearised joint problem (its residuals are linear in the deviations),
// the points associated again with the moved model once. The covariance is
// the pose block of the joint problem's inverse normal matrix: the
// deviations marginalised, so it covers what the geometry leaves uncertain.
// Without the bounds, the model is taken as exact and each block's
// placement as an independent error of each observation.
class PoseRefinement {
 public:
  PoseRefinement(const PalletModel& model, const RefinementOptions& options,
                 const BeamGeometry& geometry, const DeviationOptions* deviation_bounds = nullptr,
                 const ModelDeviation* estimate = nullptr);

  // `edge_jitter`, when given, draws each face end's observed bearing
  // uniformly within its beam gap instead of taking the gap's middle (the
  // Monte Carlo propagation of that input's distribution).
  PoseFit Fit(const std::vector<ScanPoint>& points, const Pose2d& initial,
              Rng* edge_jitter = nullptr) const;

  // GUM Supplement 1: the covariance of `samples` fits of the points with
  // their ranges perturbed by their own standard uncertainty and the face
  // ends' bearings drawn within their beam gaps and with their corners'
  // wear, from `fit`. It propagates the measurement's inputs only: the
  // geometry's priors, which the analytic covariance marginalises, are not
  // drawn (drawn over their bounds, the fits' spread was 2-4 times the
  // linearised figure, the re-association and the bounds being far from
  // linear over centimetres). `stop`, when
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
  // The deviations the covariance marginalises; empty when none.
  std::optional<DeviationPrior> deviation_prior_;
};

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_LOCALIZE_POSE_REFINEMENT_H_
