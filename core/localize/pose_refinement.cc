#include "core/localize/pose_refinement.h"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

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

struct FaceObservation {
  int point = 0;
  Eigen::Vector2d face_point = Eigen::Vector2d::Zero();  // pallet frame
  Eigen::Vector2d face_normal = Eigen::Vector2d::Zero();
  double sigma = 0.0;  // standard uncertainty of the point's distance to the face
};

struct EdgeObservation {
  Eigen::Vector2d end = Eigen::Vector2d::Zero();        // face end, pallet frame
  Eigen::Vector2d direction = Eigen::Vector2d::Zero();  // unit, LIDAR frame: observed bearing
  double sigma = 0.0;                                   // bearing standard uncertainty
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
                     Rng* edge_jitter) {
  Observations out;
  const Eigen::Vector2d sensor = pose.InverseTransform(Eigen::Vector2d::Zero());
  std::unordered_map<int, int> point_of_beam;
  for (int i = 0; i < static_cast<int>(points.size()); ++i) point_of_beam[points[i].beam] = i;

  const std::vector<Segment2d>& faces = model.segments();
  // Per face: the points on it (within slack of its ends), for the edges.
  std::vector<int> first(faces.size(), -1), last(faces.size(), -1);
  std::vector<double> first_t(faces.size()), last_t(faces.size());
  for (int i = 0; i < static_cast<int>(points.size()); ++i) {
    const Eigen::Vector2d q = pose.InverseTransform(points[i].position);
    double best = max_distance;
    int best_face = -1;
    double best_t = 0.0;
    for (int f = 0; f < static_cast<int>(faces.size()); ++f) {
      const Segment2d& face = faces[f];
      if (face.normal.dot(sensor - face.a) <= 0.0) continue;  // faces away from the sensor
      const Eigen::Vector2d along = (face.b - face.a) / face.Length();
      const double t = (q - face.a).dot(along);
      if (t < -kEdgeSlack || t > face.Length() + kEdgeSlack) continue;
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
    out.faces.push_back(
        {i, face.a, face.normal, std::hypot(points[i].range_sigma * incidence, placement)});
  }

  // A face end is seen when the beam just past the face's last point does not
  // hit the face and is not hidden by something in front of the face line.
  const double bearing_sigma = geometry.angle_increment / std::sqrt(12.0);
  for (int f = 0; f < static_cast<int>(faces.size()); ++f) {
    if (first[f] < 0 || first[f] == last[f]) continue;
    const Segment2d& face = faces[f];
    const Eigen::Vector2d n_lidar = Rotate(pose.theta, face.normal);
    const Eigen::Vector2d a_lidar = pose.Transform(face.a);
    for (const int side : {-1, +1}) {
      const int extreme = side < 0 ? first[f] : last[f];
      const int neighbour_beam = points[extreme].beam + side;
      if (neighbour_beam < 0 || neighbour_beam >= geometry.beam_count) continue;
      const double neighbour_angle = geometry.BeamAngle(neighbour_beam);
      const Eigen::Vector2d u(std::cos(neighbour_angle), std::sin(neighbour_angle));
      const double denominator = n_lidar.dot(u);
      if (std::abs(denominator) < 1e-9) continue;
      const double line_range = n_lidar.dot(a_lidar) / denominator;
      const auto it = point_of_beam.find(neighbour_beam);
      if (it != point_of_beam.end()) {
        const ScanPoint& n = points[it->second];
        const Eigen::Vector2d q = pose.InverseTransform(n.position);
        const bool on_face = std::abs(face.normal.dot(q - face.a)) < kEdgeSlack;
        const bool occluding = line_range > 0.0 && n.range < line_range - kOcclusionDepth;
        if (on_face || occluding) continue;
      }
      // Which end of the face the sweep leaves by: the one nearer the extreme.
      const double t = side < 0 ? first_t[f] : last_t[f];
      const Eigen::Vector2d end = t < 0.5 * face.Length() ? face.a : face.b;
      const double gap_fraction = edge_jitter ? edge_jitter->Uniform() : 0.5;
      const double observed =
          geometry.BeamAngle(points[extreme].beam) + gap_fraction * side * geometry.angle_increment;
      // The corner's own wear, and for a block behind the front row where it
      // was nailed: seen from the sensor, bearing uncertainties of their own.
      const double placement = placement_sigma[f / 4];
      const double position = std::hypot(face_end_sigma, placement) / pose.Transform(end).norm();
      out.edges.push_back(
          {end, {std::cos(observed), std::sin(observed)}, std::hypot(bearing_sigma, position)});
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

}  // namespace

PoseRefinement::PoseRefinement(const PalletModel& model, const RefinementOptions& options,
                               const BeamGeometry& geometry)
    : model_(model),
      options_(options),
      geometry_(geometry),
      placement_sigma_(model.blocks().size(), options.block_position_sigma) {
  // The front row, which defines the pose, is held to the sensor alone.
  const std::vector<BlockRow> rows = BlockRows(model);
  for (const int b : rows.front().blocks) placement_sigma_[b] = 0.0;
}

PoseFit PoseRefinement::Fit(const std::vector<ScanPoint>& points, const Pose2d& initial,
                            Rng* edge_jitter) const {
  PoseFit fit;
  fit.pose = initial;
  Pose2d pose = initial;
  for (int round = 0; round < kAssociationRounds; ++round) {
    const Observations obs = Observe(model_, points, pose, options_.association_distance, geometry_,
                                     placement_sigma_, options_.face_end_sigma, edge_jitter);
    if (obs.faces.size() < 3) return fit;
    const SolveOutcome outcome = Solve(points, obs, pose, options_, false);
    const bool settled = std::hypot(outcome.pose.x - pose.x, outcome.pose.y - pose.y) < 1e-4 &&
                         std::abs(AngleDifference(outcome.pose.theta, pose.theta)) < 1e-4;
    pose = outcome.pose;
    if (settled) break;
  }
  // Final solve on the settled association; its Jacobian gives the covariance.
  const Observations obs = Observe(model_, points, pose, options_.association_distance, geometry_,
                                   placement_sigma_, options_.face_end_sigma, edge_jitter);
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
