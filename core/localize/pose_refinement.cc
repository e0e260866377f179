#include "core/localize/pose_refinement.h"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/geometry/angle.h"
#include "core/model/model_deviation.h"

namespace palletdock {
namespace {

// A beam hitting a face at grazing incidence still has some uncertainty
// across the face (beam width, the model's own tolerance), so the weight of a
// point is capped as if the incidence were no flatter than this cosine.
constexpr double kMinIncidenceCosine = 0.2;
// Points this close to a face's end (along it) are left out of the distance
// fit: by a block corner it is ambiguous which face a point lies on, and a
// point put on the wrong face pulls the pose along the other one.
constexpr double kFaceEndMargin = 0.01;
// How far beyond a face's end a point may still be counted as the face's last
// point when looking for the face's end as a depth edge.
constexpr double kEdgeSlack = 0.02;
// A neighbouring return this much nearer than the face line hides the face's
// end (occlusion), so that end was not seen.
constexpr double kOcclusionDepth = 0.02;
// Conditioning below which the fit is said not to determine the pose.
constexpr double kMinReciprocalCondition = 1e-12;
constexpr int kAssociationRounds = 3;
// Gauss-Newton steps of the joint pose-and-geometry problem after the fit
// (its residuals are linear in the deviations, so two settle it), and the
// passes of them, the points associated again with the moved model between.
constexpr int kJointSteps = 2;
constexpr int kJointPasses = 2;

struct FaceObservation {
  int point = 0;
  int block = 0;
  Eigen::Vector2d face_point = Eigen::Vector2d::Zero();  // pallet frame
  Eigen::Vector2d face_normal = Eigen::Vector2d::Zero();
  double sigma = 0.0;  // standard uncertainty of the point's distance to the face
  // The same without the block's placement: what the sensor alone leaves.
  double sensor_sigma = 0.0;
  // How the face moves (pallet frame) per metre its block grows in half
  // width: along its normal for a side face, not at all for a front or back.
  Eigen::Vector2d width_direction = Eigen::Vector2d::Zero();
};

struct EdgeObservation {
  int block = 0;
  Eigen::Vector2d end = Eigen::Vector2d::Zero();        // face end, pallet frame
  Eigen::Vector2d direction = Eigen::Vector2d::Zero();  // unit, LIDAR frame: observed bearing
  double sigma = 0.0;                                   // bearing standard uncertainty
  double sensor_sigma = 0.0;                            // the same without the block's placement
  // How the end moves (pallet frame) per metre its block grows in half
  // width: outwards across for an end of a front or back face.
  Eigen::Vector2d width_direction = Eigen::Vector2d::Zero();
  // sensor_sigma where the block's half width is a parameter of its own: a
  // block's two corners worn by face_end_sigma each, independently, move
  // its width by their mean, which that parameter carries, and each end by
  // their half difference, face_end_sigma / sqrt(2), on top of it.
  double width_free_sigma = 0.0;
};

struct Observations {
  std::vector<FaceObservation> faces;
  std::vector<EdgeObservation> edges;
};

// Signed distance, across the face, of a LIDAR-frame point at the trial pose.
struct FaceDistanceResidual {
  FaceDistanceResidual(const Eigen::Vector2d& p, const FaceObservation& o)
      : px(p.x()),
        py(p.y()),
        ax(o.face_point.x()),
        ay(o.face_point.y()),
        nx(o.face_normal.x()),
        ny(o.face_normal.y()),
        inv_sigma(1.0 / o.sigma) {}

  template <typename T>
  bool operator()(const T* pose, T* residual) const {
    const T c = ceres::cos(pose[2]), s = ceres::sin(pose[2]);
    const T dx = T(px) - pose[0], dy = T(py) - pose[1];
    const T qx = c * dx + s * dy, qy = -s * dx + c * dy;
    residual[0] = (T(nx) * (qx - T(ax)) + T(ny) * (qy - T(ay))) * T(inv_sigma);
    return true;
  }

  double px, py, ax, ay, nx, ny, inv_sigma;
};

// Bearing of a face end at the trial pose against its observed bearing.
struct EdgeBearingResidual {
  explicit EdgeBearingResidual(const EdgeObservation& o)
      : ex(o.end.x()),
        ey(o.end.y()),
        ux(o.direction.x()),
        uy(o.direction.y()),
        inv_sigma(1.0 / o.sigma) {}

  template <typename T>
  bool operator()(const T* pose, T* residual) const {
    const T c = ceres::cos(pose[2]), s = ceres::sin(pose[2]);
    const T x = pose[0] + c * T(ex) - s * T(ey);
    const T y = pose[1] + s * T(ex) + c * T(ey);
    residual[0] = ceres::atan2(T(ux) * y - T(uy) * x, T(ux) * x + T(uy) * y) * T(inv_sigma);
    return true;
  }

  double ex, ey, ux, uy, inv_sigma;
};

Eigen::Vector2d Rotate(double theta, const Eigen::Vector2d& v) {
  const double c = std::cos(theta), s = std::sin(theta);
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y()};
}

Observations Observe(const PalletModel& model, const std::vector<ScanPoint>& points,
                     const Pose2d& pose, double max_distance, const BeamGeometry& geometry,
                     const std::vector<double>& placement_sigma, double face_end_sigma,
                     Rng* edge_jitter, bool width_free_wear = false) {
  Observations out;
  const PoseTransform transform(pose);
  const Eigen::Vector2d sensor = transform.InverseTransform(Eigen::Vector2d::Zero());
  // Which point each beam gave (-1: none); a beam's neighbours are looked up below.
  std::vector<int> point_of_beam(std::max(0, geometry.beam_count), -1);
  for (int i = 0; i < static_cast<int>(points.size()); ++i) {
    const int beam = points[i].beam;
    if (beam >= 0 && beam < geometry.beam_count) point_of_beam[beam] = i;
  }

  const std::vector<Segment2d>& faces = model.segments();
  // The faces turned towards the sensor, with their directions and lengths
  // computed once: every point asks each of them.
  struct SeenFace {
    int index;
    Eigen::Vector2d along;
    double length;
  };
  std::vector<SeenFace> seen;
  seen.reserve(faces.size());
  for (int f = 0; f < static_cast<int>(faces.size()); ++f) {
    const Segment2d& face = faces[f];
    if (face.normal.dot(sensor - face.a) <= 0.0) continue;  // faces away from the sensor
    const double length = face.Length();
    seen.push_back({f, (face.b - face.a) / length, length});
  }
  // Per face: the points on it (within slack of its ends), for the edges.
  std::vector<int> first(faces.size(), -1), last(faces.size(), -1);
  std::vector<double> first_t(faces.size()), last_t(faces.size());
  for (int i = 0; i < static_cast<int>(points.size()); ++i) {
    const Eigen::Vector2d q = transform.InverseTransform(points[i].position);
    double best = max_distance;
    int best_face = -1;
    double best_t = 0.0;
    for (const SeenFace& candidate : seen) {
      const int f = candidate.index;
      const Segment2d& face = faces[f];
      const double t = (q - face.a).dot(candidate.along);
      if (t < -kEdgeSlack || t > candidate.length + kEdgeSlack) continue;
      const double d = std::abs(face.normal.dot(q - face.a));
      if (d < best) {
        best = d;
        best_face = f;
        best_t = t;
      }
    }
    if (best_face < 0) continue;
    const Segment2d& face = faces[best_face];
    if (first[best_face] < 0 || points[i].beam < points[first[best_face]].beam) {
      first[best_face] = i;
      first_t[best_face] = best_t;
    }
    if (last[best_face] < 0 || points[i].beam > points[last[best_face]].beam) {
      last[best_face] = i;
      last_t[best_face] = best_t;
    }
    if (best_t < kFaceEndMargin || best_t > face.Length() - kFaceEndMargin) continue;
    const Eigen::Vector2d beam_local = Rotate(-pose.theta, points[i].position.normalized());
    const double incidence = std::max(std::abs(beam_local.dot(face.normal)), kMinIncidenceCosine);
    // A face behind the front row is where its block was nailed, within
    // block_position_sigma of the model, whatever the range noise.
    const double placement = placement_sigma[best_face / 4];
    const double sensor_sigma = points[i].range_sigma * incidence;
    const bool side_face = std::abs(face.normal.y()) > 0.5;
    out.faces.push_back({i, best_face / 4, face.a, face.normal, std::hypot(sensor_sigma, placement),
                         sensor_sigma, side_face ? face.normal : Eigen::Vector2d::Zero()});
  }

  // A face end is seen when the beam just past the face's last point does not
  // hit the face and is not hidden by something in front of the face line.
  const double bearing_sigma = geometry.angle_increment / std::sqrt(12.0);
  for (int f = 0; f < static_cast<int>(faces.size()); ++f) {
    if (first[f] < 0 || first[f] == last[f]) continue;
    const Segment2d& face = faces[f];
    const Eigen::Vector2d n_lidar = Rotate(pose.theta, face.normal);
    const Eigen::Vector2d a_lidar = transform.Transform(face.a);
    for (const int side : {-1, +1}) {
      const int extreme = side < 0 ? first[f] : last[f];
      const int neighbour_beam = points[extreme].beam + side;
      if (neighbour_beam < 0 || neighbour_beam >= geometry.beam_count) continue;
      const double neighbour_angle = geometry.BeamAngle(neighbour_beam);
      const Eigen::Vector2d u(std::cos(neighbour_angle), std::sin(neighbour_angle));
      const double denominator = n_lidar.dot(u);
      if (std::abs(denominator) < 1e-9) continue;
      const double line_range = n_lidar.dot(a_lidar) / denominator;
      if (const int neighbour = point_of_beam[neighbour_beam]; neighbour >= 0) {
        const ScanPoint& n = points[neighbour];
        const Eigen::Vector2d q = transform.InverseTransform(n.position);
        const bool on_face = std::abs(face.normal.dot(q - face.a)) < kEdgeSlack;
        const bool occluding = line_range > 0.0 && n.range < line_range - kOcclusionDepth;
        if (on_face || occluding) continue;
      }
      // Which end of the face the sweep leaves by: the one nearer the extreme.
      const double t = side < 0 ? first_t[f] : last_t[f];
      const Eigen::Vector2d end = t < 0.5 * face.Length() ? face.a : face.b;
      const double gap_fraction = edge_jitter ? edge_jitter->Uniform() : 0.5;
      // The corner's own wear, and for a block behind the front row where it
      // was nailed: seen from the sensor, bearing uncertainties of their own.
      const double placement = placement_sigma[f / 4];
      const double range = transform.Transform(end).norm();
      // The Monte Carlo propagation draws the corner's wear as well.
      // Where the fit frees the block's half width, whose prior the Monte
      // Carlo draws too, each end keeps the half difference of two corners'
      // wear (see EdgeObservation::width_free_sigma).
      const bool across_end = std::abs(face.normal.x()) > 0.5;
      const double wear_sigma =
          face_end_sigma / range / (width_free_wear && across_end ? std::sqrt(2.0) : 1.0);
      const double wear = edge_jitter ? edge_jitter->Normal(0.0, wear_sigma) : 0.0;
      const double observed = geometry.BeamAngle(points[extreme].beam) +
                              gap_fraction * side * geometry.angle_increment + wear;
      const double position = std::hypot(face_end_sigma, placement) / range;
      const double block_y = model.blocks()[f / 4].y;
      const Eigen::Vector2d width_direction =
          std::abs(face.normal.x()) > 0.5 ? Eigen::Vector2d(0.0, end.y() > block_y ? 1.0 : -1.0)
                                          : Eigen::Vector2d::Zero();
      out.edges.push_back({f / 4,
                           end,
                           {std::cos(observed), std::sin(observed)},
                           std::hypot(bearing_sigma, position),
                           std::hypot(bearing_sigma, face_end_sigma / range),
                           width_direction,
                           std::hypot(bearing_sigma, face_end_sigma / std::sqrt(2.0) / range)});
    }
  }
  return out;
}

struct SolveOutcome {
  Pose2d pose;
  double cost = 0.0;
  Eigen::Matrix3d information = Eigen::Matrix3d::Zero();  // J^T J of the robustified residuals
  int residuals = 0;
};

SolveOutcome Solve(const std::vector<ScanPoint>& points, const Observations& obs,
                   const Pose2d& initial, const RefinementOptions& options, bool want_information) {
  double block[3] = {initial.x, initial.y, initial.theta};
  ceres::Problem problem;
  for (const FaceObservation& o : obs.faces) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<FaceDistanceResidual, 1, 3>(
                                 new FaceDistanceResidual(points[o.point].position, o)),
                             new ceres::HuberLoss(options.huber_scale), block);
  }
  for (const EdgeObservation& o : obs.edges) {
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<EdgeBearingResidual, 1, 3>(new EdgeBearingResidual(o)),
        new ceres::HuberLoss(options.huber_scale), block);
  }
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_QR;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.num_threads = 1;
  solver_options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);

  SolveOutcome outcome;
  outcome.pose = {block[0], block[1], NormalizeAngle(block[2])};
  outcome.cost = summary.final_cost;
  outcome.residuals = problem.NumResiduals();
  if (want_information) {
    ceres::CRSMatrix jacobian;
    double cost = 0.0;
    problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, &jacobian);
    Eigen::MatrixXd j = Eigen::MatrixXd::Zero(jacobian.num_rows, 3);
    for (int r = 0; r < jacobian.num_rows; ++r) {
      for (int k = jacobian.rows[r]; k < jacobian.rows[r + 1]; ++k)
        j(r, jacobian.cols[k]) = jacobian.values[k];
    }
    outcome.information = j.transpose() * j;
  }
  return outcome;
}

// One Gauss-Newton step of the joint problem over the pose and the pallet's
// geometry deviations (width scale, row offsets, each block's placement
// behind the front row, each block's half width), linearised at `pose` with
// the deviations at the model's figures and their priors centred there, and
// the pose block's information once the deviations are marginalised (its
// Schur complement). The observations carry the sensor's uncertainty alone:
// a block's placement and width are unknowns shared by every point on its
// faces, not independent errors of each point. Each row keeps the weight
// the Huber loss gives its residual (iteratively reweighted least squares).
struct JointStep {
  Eigen::Vector3d pose_step = Eigen::Vector3d::Zero();
  Eigen::VectorXd deviations;  // the deviations after the step, against the model fitted
  Eigen::Matrix3d information = Eigen::Matrix3d::Zero();
  double weighted_squares = 0.0;  // after the step, priors included
  int observations = 0;
};

JointStep SolveJointStep(const std::vector<ScanPoint>& points, const Observations& obs,
                         const Pose2d& pose, const DeviationPrior& prior, double huber_scale) {
  const int m = prior.Size();
  const int n = 3 + m;
  const int rows_count = static_cast<int>(obs.faces.size() + obs.edges.size());
  Eigen::MatrixXd jacobian = Eigen::MatrixXd::Zero(rows_count, n);
  Eigen::VectorXd residual(rows_count), weight(rows_count);
  const PoseTransform transform(pose);
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  Eigen::Matrix2d rotation;
  rotation << c, -s, s, c;
  int k = 0;
  // d(residual) / d(deviation) from the residual's gradient against the
  // feature's position (pallet frame).
  auto add_deviation_terms = [&](int block, const Eigen::Vector2d& gradient,
                                 const Eigen::Vector2d& width_direction) {
    if (prior.width_index >= 0)
      jacobian(k, 3 + prior.width_index) += gradient.y() * prior.block_y[block];
    if (const int r = prior.row_index[block]; r >= 0) jacobian(k, 3 + r) += gradient.x();
    if (const int b = prior.block_index[block]; b >= 0) {
      jacobian(k, 3 + b) += gradient.x();
      jacobian(k, 3 + b + 1) += gradient.y();
    }
    if (const int w = prior.half_width_index[block]; w >= 0)
      jacobian(k, 3 + w) += gradient.dot(width_direction);
  };
  auto set_residual = [&](double value, double sigma, double fit_sigma) {
    residual(k) = value / sigma;
    // Huber: a residual beyond its scale (in the fit's own units) is
    // weighted by scale / |r|.
    const double a = std::abs(value / fit_sigma);
    weight(k) = a <= huber_scale ? 1.0 : huber_scale / a;
  };
  for (const FaceObservation& o : obs.faces) {
    const Eigen::Vector2d q = transform.InverseTransform(points[o.point].position);
    const double inv_sigma = 1.0 / o.sensor_sigma;
    jacobian.row(k).head<2>() = -(rotation * o.face_normal).transpose() * inv_sigma;
    jacobian(k, 2) = o.face_normal.dot(Eigen::Vector2d(q.y(), -q.x())) * inv_sigma;
    add_deviation_terms(o.block, -o.face_normal * inv_sigma, o.width_direction);
    set_residual(o.face_normal.dot(q - o.face_point), o.sensor_sigma, o.sigma);
    ++k;
  }
  for (const EdgeObservation& o : obs.edges) {
    const Eigen::Vector2d arm = rotation * o.end;
    const Eigen::Vector2d p = pose.Translation() + arm;
    const Eigen::Vector2d bearing_gradient = Eigen::Vector2d(-p.y(), p.x()) / p.squaredNorm();
    const bool width_free =
        prior.half_width_index[o.block] >= 0 && o.width_direction.squaredNorm() > 0.0;
    const double sigma = width_free ? o.width_free_sigma : o.sensor_sigma;
    const double inv_sigma = 1.0 / sigma;
    jacobian.row(k).head<2>() = bearing_gradient.transpose() * inv_sigma;
    jacobian(k, 2) = bearing_gradient.dot(Eigen::Vector2d(-arm.y(), arm.x())) * inv_sigma;
    add_deviation_terms(o.block, rotation.transpose() * bearing_gradient * inv_sigma,
                        o.width_direction);
    set_residual(std::atan2(o.direction.x() * p.y() - o.direction.y() * p.x(),
                            o.direction.x() * p.x() + o.direction.y() * p.y()),
                 sigma, o.sigma);
    ++k;
  }
  const Eigen::MatrixXd weighted = weight.asDiagonal() * jacobian;
  Eigen::MatrixXd h = jacobian.transpose() * weighted;
  Eigen::VectorXd gradient = weighted.transpose() * residual;
  JointStep out;
  out.observations = rows_count;
  if (m > 0) {
    // Priors centred on the drawing: the model fitted may already stand off
    // it by prior.offset.
    const Eigen::VectorXd precision = prior.sigma.cwiseInverse().cwiseAbs2();
    h.bottomRightCorner(m, m).diagonal() += precision;
    gradient.tail(m) += precision.cwiseProduct(prior.offset);
  }
  // A uniform prior bounds its deviation: one the step would take past its
  // bound is held there and the rest solved again (an active set; without
  // it a half EUR pallet's side stretched into its front beyond the
  // bounds the deviation estimator keeps).
  Eigen::VectorXd step = Eigen::VectorXd::Zero(n);
  std::vector<bool> held(n, false);
  std::vector<int> free;
  for (int pass = 0; pass <= m; ++pass) {
    free.clear();
    for (int i = 0; i < n; ++i)
      if (!held[i]) free.push_back(i);
    // The free parameters' normal equations with the held ones at their values.
    const Eigen::VectorXd rhs = -(gradient + h * step)(free);
    const Eigen::VectorXd free_step = h(free, free).ldlt().solve(rhs);
    for (size_t i = 0; i < free.size(); ++i) step(free[i]) += free_step(i);
    bool changed = false;
    for (int j = 0; j < m; ++j) {
      const double value = prior.offset(j) + step(3 + j);
      if (held[3 + j] || (value >= prior.lower(j) && value <= prior.upper(j))) continue;
      held[3 + j] = true;
      step(3 + j) = std::clamp(value, prior.lower(j), prior.upper(j)) - prior.offset(j);
      changed = true;
    }
    if (!changed) break;
    // The free ones start again from zero against the held values.
    for (const int i : free)
      if (!held[i]) step(i) = 0.0;
  }
  out.pose_step = step.head<3>();
  out.deviations = step.tail(m);
  const Eigen::VectorXd after = residual + jacobian * step;
  out.weighted_squares = after.dot(weight.asDiagonal() * after);
  if (m > 0)
    out.weighted_squares += (prior.offset + step.tail(m)).cwiseQuotient(prior.sigma).squaredNorm();
  // The pose's information with every deviation marginalised, those held
  // at a bound too: a block as drawn stands at its bound (no wider), and
  // held as known there the heading and the position across came out half
  // the spread of the Monte Carlo propagation, which draws its prior.
  if (m > 0) {
    out.information =
        h.topLeftCorner<3, 3>() -
        h.topRightCorner(3, m) * h.bottomRightCorner(m, m).ldlt().solve(h.bottomLeftCorner(m, 3));
  } else {
    out.information = h.topLeftCorner<3, 3>();
  }
  return out;
}

}  // namespace

PoseRefinement::PoseRefinement(const PalletModel& model, const RefinementOptions& options,
                               const BeamGeometry& geometry,
                               const DeviationOptions* deviation_bounds,
                               const ModelDeviation* estimate)
    : model_(model),
      options_(options),
      geometry_(geometry),
      placement_sigma_(model.blocks().size(), options.block_position_sigma) {
  // The front row, which defines the pose, is held to the sensor alone.
  const std::vector<BlockRow> rows = BlockRows(model);
  for (const int b : rows.front().blocks) placement_sigma_[b] = 0.0;
  if (!options.marginalize_deviations || !deviation_bounds) return;
  const size_t n = model.blocks().size();
  DeviationPrior prior;
  prior.row_index.assign(n, -1);
  prior.block_index.assign(n, -1);
  prior.block_y.resize(n);
  std::vector<double> sigma, offset, lower, upper;
  // Symmetric bounds unless said otherwise.
  auto bounded = [&](double bound) {
    lower.push_back(-bound);
    upper.push_back(bound);
  };
  // A deviation uniform within +-bound has the standard uncertainty
  // bound / sqrt(3) (GUM 4.3.7).
  const double uniform = 1.0 / std::sqrt(3.0);
  if (deviation_bounds->enabled && rows.front().blocks.size() >= 2 &&
      deviation_bounds->max_width_scale > 0.0) {
    prior.width_index = 0;
    sigma.push_back(deviation_bounds->max_width_scale * uniform);
    offset.push_back(estimate ? estimate->width_scale : 0.0);
    bounded(deviation_bounds->max_width_scale);
  }
  for (size_t r = 1; r < rows.size() && deviation_bounds->enabled; ++r) {
    const double bound =
        std::max(deviation_bounds->min_row_bound,
                 deviation_bounds->max_row_fraction * (rows[r].x - rows.front().x));
    if (bound <= 0.0) continue;
    for (const int b : rows[r].blocks) prior.row_index[b] = static_cast<int>(sigma.size());
    sigma.push_back(bound * uniform);
    offset.push_back(estimate && r < estimate->row_offsets.size() ? estimate->row_offsets[r] : 0.0);
    bounded(bound);
  }
  prior.half_width_index.assign(n, -1);
  for (size_t b = 0; b < n; ++b) {
    const PalletBlock& block = model.blocks()[b];
    // d(y) / d(width scale): the drawing's y, which the model scaled.
    prior.block_y[b] = block.y / (1.0 + (estimate ? estimate->width_scale : 0.0));
    // A block's width within max_block_shrink of the drawing, either way.
    if (deviation_bounds->enabled && deviation_bounds->max_block_shrink > 0.0) {
      prior.half_width_index[b] = static_cast<int>(sigma.size());
      sigma.push_back(0.5 * block.width * deviation_bounds->max_block_shrink * uniform);
      const double scale = estimate ? estimate->block_scale : 0.0;
      const double drawn = block.width / (1.0 + scale);
      offset.push_back(0.5 * drawn * scale);
      // Worn blocks are narrower than drawn, never wider: the half width
      // lies within max_block_shrink of the drawing's, below it.
      lower.push_back(-0.5 * drawn * deviation_bounds->max_block_shrink);
      upper.push_back(0.0);
    }
    if (placement_sigma_[b] <= 0.0) continue;
    prior.block_index[b] = static_cast<int>(sigma.size());
    sigma.push_back(placement_sigma_[b]);
    sigma.push_back(placement_sigma_[b]);
    offset.insert(offset.end(), 2, 0.0);  // the fit's model has its row's place
    bounded(std::sqrt(3.0) * placement_sigma_[b]);
    bounded(std::sqrt(3.0) * placement_sigma_[b]);
  }
  prior.sigma =
      Eigen::Map<const Eigen::VectorXd>(sigma.data(), static_cast<Eigen::Index>(sigma.size()));
  prior.offset =
      Eigen::Map<const Eigen::VectorXd>(offset.data(), static_cast<Eigen::Index>(offset.size()));
  prior.lower =
      Eigen::Map<const Eigen::VectorXd>(lower.data(), static_cast<Eigen::Index>(lower.size()));
  prior.upper =
      Eigen::Map<const Eigen::VectorXd>(upper.data(), static_cast<Eigen::Index>(upper.size()));
  deviation_prior_ = std::move(prior);
}

PoseFit PoseRefinement::Fit(const std::vector<ScanPoint>& points, const Pose2d& initial,
                            Rng* edge_jitter) const {
  PoseFit fit;
  fit.pose = initial;
  Pose2d pose = initial;
  for (int round = 0; round < kAssociationRounds; ++round) {
    const Observations obs =
        Observe(model_, points, pose, options_.association_distance, geometry_, placement_sigma_,
                options_.face_end_sigma, edge_jitter, deviation_prior_.has_value());
    if (obs.faces.size() < 3) return fit;
    const SolveOutcome outcome = Solve(points, obs, pose, options_, false);
    const bool settled = std::hypot(outcome.pose.x - pose.x, outcome.pose.y - pose.y) < 1e-4 &&
                         std::abs(AngleDifference(outcome.pose.theta, pose.theta)) < 1e-4;
    pose = outcome.pose;
    if (settled) break;
  }
  // Final solve on the settled association; its Jacobian gives the covariance.
  const Observations obs =
      Observe(model_, points, pose, options_.association_distance, geometry_, placement_sigma_,
              options_.face_end_sigma, edge_jitter, deviation_prior_.has_value());
  if (obs.faces.size() < 3) return fit;
  const SolveOutcome outcome = Solve(points, obs, pose, options_, true);
  fit.pose = outcome.pose;
  fit.points_fitted = static_cast<int>(obs.faces.size());

  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(outcome.information);
  const Eigen::Vector3d singular = svd.singularValues();
  if (singular(0) <= 0.0 || singular(2) / singular(0) < kMinReciprocalCondition) return fit;
  fit.covariance = outcome.information.inverse();
  // 2 * cost is the (robustified) weighted sum of squares.
  const int dof = std::max(1, outcome.residuals - 3);
  fit.variance_factor = 2.0 * outcome.cost / dof;
  fit.covariance *= std::max(1.0, fit.variance_factor);
  fit.covariance_ok = fit.covariance.allFinite();
  if (deviation_prior_) {
    // The pose and the geometry fitted jointly: Gauss-Newton steps from the
    // fit with the geometry held, each observation reweighted by its Huber
    // loss; the residuals are linear in the deviations, so two steps settle.
    JointStep joint;
    Pose2d joint_pose = fit.pose;
    DeviationPrior prior = *deviation_prior_;
    Observations joint_obs = obs;
    std::optional<PalletModel> moved;
    for (int pass = 0; pass < kJointPasses; ++pass) {
      for (int step = 0; step < kJointSteps; ++step) {
        joint = SolveJointStep(points, joint_obs, joint_pose, prior, options_.huber_scale);
        joint_pose = {joint_pose.x + joint.pose_step.x(), joint_pose.y + joint.pose_step.y(),
                      NormalizeAngle(joint_pose.theta + joint.pose_step.z())};
      }
      if (pass + 1 == kJointPasses) break;
      // The points associated again with the model as the joint step moved
      // it: held to the deviation estimator's figures, a row or a block a
      // centimetre off kept some of its points out of the fit or on the
      // wrong face, and single real frames settled 1-2 cm across apart.
      std::vector<PalletBlock> blocks = (moved ? *moved : model_).blocks();
      const Eigen::VectorXd& d = joint.deviations;
      for (size_t b = 0; b < blocks.size(); ++b) {
        if (prior.width_index >= 0) blocks[b].y += prior.block_y[b] * d(prior.width_index);
        if (prior.row_index[b] >= 0) blocks[b].x += d(prior.row_index[b]);
        if (prior.block_index[b] >= 0) {
          blocks[b].x += d(prior.block_index[b]);
          blocks[b].y += d(prior.block_index[b] + 1);
        }
        if (prior.half_width_index[b] >= 0) blocks[b].width += 2.0 * d(prior.half_width_index[b]);
      }
      StatusOr<PalletModel> next = PalletModel::Create(model_.name(), model_.symmetric_half_turn(),
                                                       std::move(blocks), model_.entry_faces());
      if (!next.ok()) break;
      moved = std::move(next).value();
      prior.offset += d;
      joint_obs = Observe(*moved, points, joint_pose, options_.association_distance, geometry_,
                          placement_sigma_, options_.face_end_sigma, edge_jitter,
                          deviation_prior_.has_value());
      if (joint_obs.faces.size() < 3) return fit;
    }
    const Eigen::JacobiSVD<Eigen::Matrix3d> joint_svd(joint.information);
    const Eigen::Vector3d js = joint_svd.singularValues();
    if (!(js(0) > 0.0 && js(2) / js(0) >= kMinReciprocalCondition) || !joint_pose.IsFinite())
      return fit;
    fit.pose = joint_pose;
    // The a-posteriori variance factor of the joint problem (the priors'
    // residuals count, and so do their parameters: dof = observations - 3).
    const double joint_factor = joint.weighted_squares / std::max(1, joint.observations - 3);
    fit.covariance = joint.information.inverse() * std::max(1.0, joint_factor);
    fit.covariance_ok = fit.covariance.allFinite();
  }
  return fit;
}

std::optional<Eigen::Matrix3d> PoseRefinement::MonteCarloCovariance(
    const std::vector<ScanPoint>& points, const PoseFit& fit, int samples, Rng& rng,
    const std::function<bool()>& stop) const {
  std::vector<Eigen::Vector3d> poses;
  poses.reserve(samples);
  std::vector<ScanPoint> perturbed = points;
  // When the residuals show more noise than the sensor model (a Type A
  // evaluation, as the analytic covariance uses), the ranges are perturbed
  // with that larger uncertainty.
  const double noise_scale = std::sqrt(std::max(1.0, fit.variance_factor));
  for (int k = 0; k < samples; ++k) {
    if (stop && stop()) return std::nullopt;
    for (size_t i = 0; i < points.size(); ++i) {
      const double dr = rng.Normal(0.0, noise_scale * points[i].range_sigma);
      perturbed[i].position = points[i].position + dr * points[i].position.normalized();
      perturbed[i].range = points[i].range + dr;
    }
    const PoseFit f = Fit(perturbed, fit.pose, &rng);
    if (f.points_fitted == 0) continue;
    poses.emplace_back(f.pose.x, f.pose.y,
                       fit.pose.theta + AngleDifference(f.pose.theta, fit.pose.theta));
  }
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  if (poses.size() < 2) return cov;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : poses) mean += p;
  mean /= static_cast<double>(poses.size());
  for (const auto& p : poses) cov += (p - mean) * (p - mean).transpose();
  return cov / static_cast<double>(poses.size() - 1);
}

}  // namespace palletdock
