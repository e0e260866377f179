#include "core/vision/extrinsic_calibration.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

#include "core/common/option_checks.h"

namespace palletdock {
namespace {

struct PointToPlane {
  PointToPlane(const Eigen::Vector3d& n, double d, const Eigen::Vector2d& p)
      : n_(n), d_(d), p_(p) {}

  template <typename T>
  bool operator()(const T* rotation, const T* translation, T* residual) const {
    const T p[3] = {T(p_.x()), T(p_.y()), T(0.0)};
    T q[3];
    ceres::AngleAxisRotatePoint(rotation, p, q);
    residual[0] = T(n_.x()) * (q[0] + translation[0]) + T(n_.y()) * (q[1] + translation[1]) +
                  T(n_.z()) * (q[2] + translation[2]) - T(d_);
    return true;
  }

  Eigen::Vector3d n_;
  double d_;
  Eigen::Vector2d p_;
};

// A laser point's distance to its board, the board's pose being a parameter.
struct PointToBoard {
  PointToBoard(const Eigen::Vector2d& p, double sigma) : p_(p), sigma_(sigma) {}

  template <typename T>
  bool operator()(const T* rotation, const T* translation, const T* board_rotation,
                  const T* board_translation, T* residual) const {
    const T p[3] = {T(p_.x()), T(p_.y()), T(0.0)};
    T q[3];
    ceres::AngleAxisRotatePoint(rotation, p, q);
    const T e3[3] = {T(0.0), T(0.0), T(1.0)};
    T n[3];
    ceres::AngleAxisRotatePoint(board_rotation, e3, n);
    residual[0] = (n[0] * (q[0] + translation[0] - board_translation[0]) +
                   n[1] * (q[1] + translation[1] - board_translation[1]) +
                   n[2] * (q[2] + translation[2] - board_translation[2])) /
                  T(sigma_);
    return true;
  }

  Eigen::Vector2d p_;
  double sigma_;
};

// A corner's reprojection error through OpenCV's camera model (k1, k2, p1,
// p2, k3; the rational terms, if any, are not modelled and must be zero).
struct CornerReprojection {
  CornerReprojection(const cv::Point3f& object, const cv::Point2f& image,
                     const CameraCalibration& camera, double sigma)
      : object_(object), image_(image), sigma_(sigma) {
    fx_ = camera.camera_matrix(0, 0);
    fy_ = camera.camera_matrix(1, 1);
    cx_ = camera.camera_matrix(0, 2);
    cy_ = camera.camera_matrix(1, 2);
    skew_ = camera.camera_matrix(0, 1);
    for (size_t i = 0; i < std::min<size_t>(5, camera.dist_coeffs.size()); ++i)
      dist_[i] = camera.dist_coeffs[i];
  }

  template <typename T>
  bool operator()(const T* board_rotation, const T* board_translation, T* residual) const {
    const T p[3] = {T(object_.x), T(object_.y), T(object_.z)};
    T q[3];
    ceres::AngleAxisRotatePoint(board_rotation, p, q);
    for (int i = 0; i < 3; ++i) q[i] += board_translation[i];
    const T x = q[0] / q[2], y = q[1] / q[2];
    const T r2 = x * x + y * y;
    const T radial = T(1.0) + r2 * (T(dist_[0]) + r2 * (T(dist_[1]) + r2 * T(dist_[4])));
    const T xd = x * radial + T(2.0 * dist_[2]) * x * y + T(dist_[3]) * (r2 + T(2.0) * x * x);
    const T yd = y * radial + T(dist_[2]) * (r2 + T(2.0) * y * y) + T(2.0 * dist_[3]) * x * y;
    residual[0] = (T(fx_) * xd + T(skew_) * yd + T(cx_) - T(image_.x)) / T(sigma_);
    residual[1] = (T(fy_) * yd + T(cy_) - T(image_.y)) / T(sigma_);
    return true;
  }

  cv::Point3f object_;
  cv::Point2f image_;
  double sigma_;
  double fx_ = 0, fy_ = 0, cx_ = 0, cy_ = 0, skew_ = 0;
  double dist_[5] = {0, 0, 0, 0, 0};
};

}  // namespace

StatusOr<BoardObservation> BoardPlaneFromCorners(const std::vector<cv::Point2f>& corners,
                                                 const ChessboardSpec& board,
                                                 const CameraCalibration& intrinsics) {
  if (std::string error; !board.IsValid(&error)) return Status::InvalidArgument("board." + error);
  if (static_cast<int>(corners.size()) != board.columns * board.rows)
    return Status::InvalidArgument("corners: expected " +
                                   std::to_string(board.columns * board.rows) + ", got " +
                                   std::to_string(corners.size()));
  cv::Mat k, rvec, tvec;
  cv::eigen2cv(intrinsics.camera_matrix, k);
  const cv::Mat dist(intrinsics.dist_coeffs, true);
  // A plane seen small has two poses that reproject almost alike; IPPE
  // gives both and the better is kept, then Levenberg-Marquardt polishes it.
  std::vector<cv::Mat> rvecs, tvecs;
  std::vector<double> errors;
  const std::vector<cv::Point3f> object = board.ObjectPoints();
  if (cv::solvePnPGeneric(object, corners, k, dist, rvecs, tvecs, false, cv::SOLVEPNP_IPPE,
                          cv::noArray(), cv::noArray(), errors) < 1)
    return Status::InvalidArgument("corners: PnP found no board pose");
  const size_t best = std::min_element(errors.begin(), errors.end()) - errors.begin();
  rvec = rvecs[best];
  tvec = tvecs[best];
  cv::solvePnPRefineLM(object, corners, k, dist, rvec, tvec);
  cv::Mat r;
  cv::Rodrigues(rvec, r);
  Eigen::Matrix3d rotation;
  Eigen::Vector3d translation;
  cv::cv2eigen(r, rotation);
  cv::cv2eigen(tvec, translation);
  BoardObservation obs;
  obs.corners = corners;
  obs.object_points = object;
  cv::cv2eigen(rvec, obs.board_rotation);
  obs.board_translation = translation;
  obs.normal = rotation.col(2);
  obs.distance = obs.normal.dot(translation);
  if (obs.distance < 0.0) {
    obs.normal = -obs.normal;
    obs.distance = -obs.distance;
  }
  return obs;
}

bool BoardPointOptions::IsValid(std::string* error) const {
  if (!(std::isfinite(min_angle) && std::isfinite(max_angle) && min_angle < max_angle))
    return OptionError(error, "min_angle: must be finite and below max_angle");
  if (!(std::isfinite(max_gap) && max_gap > 0.0))
    return OptionError(error, "max_gap: must be positive");
  if (!(std::isfinite(max_line_distance) && max_line_distance > 0.0))
    return OptionError(error, "max_line_distance: must be positive");
  if (edge_beams < 0 || edge_beams > 100)
    return OptionError(error, "edge_beams: must be in [0, 100]");
  if (min_points < 3) return OptionError(error, "min_points: must be at least 3");
  return true;
}

StatusOr<std::vector<Eigen::Vector2d>> ExtractBoardPoints(const std::vector<LaserScan>& scans,
                                                          const BoardPointOptions& options) {
  PALLETDOCK_RETURN_IF_ERROR(ValidateScanSet(scans));
  if (std::string error; !options.IsValid(&error)) return Status::InvalidArgument(error);
  const StatusOr<AveragedScan> averaged = AverageScans(scans);
  if (!averaged.ok()) return averaged.status();
  const AveragedScan& scan = *averaged;
  // Runs of consecutive returns without a jump.
  std::vector<Eigen::Vector2d> best, run;
  auto close_run = [&]() {
    if (run.size() > best.size()) best = run;
    run.clear();
  };
  for (int i = 0; i < static_cast<int>(scan.ranges.size()); ++i) {
    const double a = scan.geometry.BeamAngle(i);
    if (a < options.min_angle || a > options.max_angle) continue;
    if (!scan.IsReturn(i)) {
      close_run();
      continue;
    }
    const Eigen::Vector2d p = scan.ranges[i] * Eigen::Vector2d(std::cos(a), std::sin(a));
    if (!run.empty() && (p - run.back()).norm() > options.max_gap) close_run();
    run.push_back(p);
  }
  close_run();
  const int edge = options.edge_beams;
  if (static_cast<int>(best.size()) < options.min_points + 2 * edge)
    return Status::NotFound("no board in the angular window: too few returns in one run");
  std::vector<cv::Point2f> points;
  for (size_t i = edge; i + edge < best.size(); ++i)
    points.emplace_back(static_cast<float>(best[i].x()), static_cast<float>(best[i].y()));
  cv::Vec4f line;
  cv::fitLine(points, line, cv::DIST_HUBER, 0, 0.01, 0.01);
  const Eigen::Vector2d dir(line[0], line[1]), origin(line[2], line[3]);
  const Eigen::Vector2d normal(-dir.y(), dir.x());
  std::vector<Eigen::Vector2d> on_board;
  for (const cv::Point2f& p : points) {
    const Eigen::Vector2d q(p.x, p.y);
    if (std::abs(normal.dot(q - origin)) <= options.max_line_distance) on_board.push_back(q);
  }
  if (static_cast<int>(on_board.size()) < options.min_points)
    return Status::NotFound("no board in the angular window: too few returns on a line");
  return on_board;
}

bool ExtrinsicCalibrationOptions::IsValid(std::string* error) const {
  if (max_iterations < 1 || max_iterations > 10000)
    return OptionError(error, "max_iterations: must be in [1, 10000]");
  if (!(std::isfinite(corner_sigma) && corner_sigma > 0.0))
    return OptionError(error, "corner_sigma: must be positive");
  if (!(std::isfinite(laser_sigma) && laser_sigma > 0.0))
    return OptionError(error, "laser_sigma: must be positive");
  return true;
}

namespace {

// Every observation's plane and laser points are usable; `rows` counts the
// laser points of all.
Status CheckObservations(const std::vector<BoardObservation>& observations, int* rows) {
  if (observations.size() < 3)
    return Status::InvalidArgument("observations: need at least 3 board poses");
  *rows = 0;
  for (size_t i = 0; i < observations.size(); ++i) {
    const BoardObservation& o = observations[i];
    const std::string name = "observations[" + std::to_string(i) + "]";
    if (!o.normal.allFinite() || std::abs(o.normal.norm() - 1.0) > 1e-6 ||
        !std::isfinite(o.distance))
      return Status::InvalidArgument(name + ".normal: must be a finite unit vector");
    if (o.laser_points.size() < 2)
      return Status::InvalidArgument(name + ".laser_points: need at least 2");
    for (const Eigen::Vector2d& p : o.laser_points) {
      if (!p.allFinite()) return Status::InvalidArgument(name + ".laser_points: must be finite");
    }
    *rows += static_cast<int>(o.laser_points.size());
  }
  return Status::Ok();
}

// The closed-form estimate (Zhang & Pless): n^T H (x, y, 1)^T = d is linear
// in the 9 entries of H, whose first two columns are the rotation's and the
// third the translation; the rotation is the nearest one to them.
Status ClosedFormExtrinsics(const std::vector<BoardObservation>& observations, int rows,
                            Eigen::Matrix3d* rotation, Eigen::Vector3d* translation) {
  Eigen::MatrixXd a(rows, 9);
  Eigen::VectorXd b(rows);
  int row = 0;
  for (const BoardObservation& o : observations) {
    for (const Eigen::Vector2d& p : o.laser_points) {
      a.block<1, 3>(row, 0) = p.x() * o.normal.transpose();
      a.block<1, 3>(row, 3) = p.y() * o.normal.transpose();
      a.block<1, 3>(row, 6) = o.normal.transpose();
      b(row) = o.distance;
      ++row;
    }
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd s = svd.singularValues();
  if (s(8) < 1e-9 * s(0))
    return Status::InvalidArgument(
        "observations: the board poses do not determine the extrinsics (tilt the board "
        "differently between poses)");
  const Eigen::VectorXd h = svd.solve(b);
  Eigen::Matrix3d approx;
  approx.col(0) = h.segment<3>(0);
  approx.col(1) = h.segment<3>(3);
  approx.col(2) = approx.col(0).cross(approx.col(1));
  const Eigen::JacobiSVD<Eigen::Matrix3d> polar(approx, Eigen::ComputeFullU | Eigen::ComputeFullV);
  *rotation = polar.matrixU() * polar.matrixV().transpose();
  if (rotation->determinant() < 0.0) {
    Eigen::Matrix3d u = polar.matrixU();
    u.col(2) = -u.col(2);
    *rotation = u * polar.matrixV().transpose();
  }
  *translation = h.segment<3>(6);
  return Status::Ok();
}

// The refinement's residuals: laser points to their board planes (the
// planes fixed), or, `joint`, to the boards whose poses are refined with
// their corners' reprojection errors (`boards` holds those poses).
void AddResiduals(const std::vector<BoardObservation>& observations,
                  const ExtrinsicCalibrationOptions& options, const CameraCalibration* intrinsics,
                  bool joint, double* rvec, double* tvec,
                  std::vector<std::array<double, 6>>* boards, ceres::Problem* problem) {
  for (size_t i = 0; i < observations.size(); ++i) {
    const BoardObservation& o = observations[i];
    if (!joint) {
      for (const Eigen::Vector2d& p : o.laser_points) {
        problem->AddResidualBlock(new ceres::AutoDiffCostFunction<PointToPlane, 1, 3, 3>(
                                      new PointToPlane(o.normal, o.distance, p)),
                                  nullptr, rvec, tvec);
      }
      continue;
    }
    double* board = (*boards)[i].data();
    for (int k = 0; k < 3; ++k) {
      board[k] = o.board_rotation[k];
      board[3 + k] = o.board_translation[k];
    }
    for (const Eigen::Vector2d& p : o.laser_points) {
      problem->AddResidualBlock(new ceres::AutoDiffCostFunction<PointToBoard, 1, 3, 3, 3, 3>(
                                    new PointToBoard(p, options.laser_sigma)),
                                nullptr, rvec, tvec, board, board + 3);
    }
    for (size_t c = 0; c < o.corners.size(); ++c) {
      problem->AddResidualBlock(
          new ceres::AutoDiffCostFunction<CornerReprojection, 2, 3, 3>(new CornerReprojection(
              o.object_points[c], o.corners[c], *intrinsics, options.corner_sigma)),
          nullptr, board, board + 3);
    }
  }
}

// RMS of the laser points' distances to their boards (the refined boards
// when `joint`), in metres.
double LaserRms(const std::vector<BoardObservation>& observations, bool joint,
                const std::vector<std::array<double, 6>>& boards, const Eigen::Matrix3d& rotation,
                const Eigen::Vector3d& translation, int rows) {
  double ssr = 0.0;
  for (size_t i = 0; i < observations.size(); ++i) {
    const BoardObservation& o = observations[i];
    Eigen::Vector3d n = o.normal;
    double d = o.distance;
    if (joint) {
      const double e3[3] = {0.0, 0.0, 1.0};
      double nn[3];
      ceres::AngleAxisRotatePoint(boards[i].data(), e3, nn);
      n = Eigen::Vector3d(nn[0], nn[1], nn[2]);
      d = n.dot(Eigen::Vector3d(boards[i][3], boards[i][4], boards[i][5]));
    }
    for (const Eigen::Vector2d& p : o.laser_points) {
      const double r = n.dot(rotation * Eigen::Vector3d(p.x(), p.y(), 0.0) + translation) - d;
      ssr += r * r;
    }
  }
  return std::sqrt(ssr / rows);
}

// The 6x6 covariance of (rotation vector, translation) at the solution.
Status ExtrinsicCovariance(ceres::Problem* problem, const ceres::Solver::Summary& summary,
                           const double* rvec, const double* tvec,
                           Eigen::Matrix<double, 6, 6>* out) {
  ceres::Covariance::Options cov_options;
  ceres::Covariance covariance(cov_options);
  const std::vector<std::pair<const double*, const double*>> blocks = {
      {rvec, rvec}, {rvec, tvec}, {tvec, tvec}};
  if (!covariance.Compute(blocks, problem))
    return Status::InvalidArgument(
        "observations: the extrinsics' covariance is singular (board poses too alike)");
  double rr[9], rt[9], tt[9];
  covariance.GetCovarianceBlock(rvec, rvec, rr);
  covariance.GetCovarianceBlock(rvec, tvec, rt);
  covariance.GetCovarianceBlock(tvec, tvec, tt);
  // Ceres takes residuals as unit-variance; scale by the residuals' variance
  // (the reduced chi-square when they are already weighted by their sigmas).
  const int residuals = summary.num_residuals_reduced;
  const int parameters = summary.num_effective_parameters_reduced;
  const double variance =
      residuals > parameters ? 2.0 * summary.final_cost / (residuals - parameters) : 0.0;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      (*out)(i, j) = variance * rr[3 * i + j];
      (*out)(i, 3 + j) = variance * rt[3 * i + j];
      (*out)(3 + j, i) = variance * rt[3 * i + j];
      (*out)(3 + i, 3 + j) = variance * tt[3 * i + j];
    }
  }
  return Status::Ok();
}

}  // namespace

StatusOr<ExtrinsicCalibrationResult> CalibrateExtrinsics(
    const std::vector<BoardObservation>& observations, const ExtrinsicCalibrationOptions& options,
    const CameraCalibration* intrinsics) {
  if (std::string error; !options.IsValid(&error)) return Status::InvalidArgument(error);
  int rows = 0;
  PALLETDOCK_RETURN_IF_ERROR(CheckObservations(observations, &rows));
  ExtrinsicCalibrationResult result;
  Eigen::Matrix3d rotation;
  PALLETDOCK_RETURN_IF_ERROR(
      ClosedFormExtrinsics(observations, rows, &rotation, &result.initial_translation));
  result.initial_rotation = rotation;
  result.poses = static_cast<int>(observations.size());
  result.points = rows;

  double rvec[3], tvec[3];
  const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> r_row = rotation;
  ceres::RotationMatrixToAngleAxis(ceres::RowMajorAdapter3x3(r_row.data()), rvec);
  for (int i = 0; i < 3; ++i) tvec[i] = result.initial_translation[i];
  bool joint = intrinsics != nullptr;
  for (const BoardObservation& o : observations) {
    joint = joint && !o.corners.empty() && o.corners.size() == o.object_points.size();
  }
  if (joint && intrinsics->dist_coeffs.size() > 5)
    return Status::InvalidArgument("intrinsics.dist_coeffs: the joint refinement models 5 at most");
  // Per pose: the board's pose, refined jointly (copied, as Ceres edits it).
  std::vector<std::array<double, 6>> boards(observations.size());
  ceres::Problem problem;
  AddResiduals(observations, options, intrinsics, joint, rvec, tvec, &boards, &problem);
  ceres::Solver::Options solver;
  solver.linear_solver_type = joint ? ceres::DENSE_SCHUR : ceres::DENSE_QR;
  solver.max_num_iterations = options.max_iterations;
  solver.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  result.solver_report = summary.BriefReport();
  if (!summary.IsSolutionUsable())
    return Status::Internal("extrinsic refinement failed: " + summary.BriefReport());
  Eigen::Matrix<double, 3, 3, Eigen::RowMajor> refined;
  ceres::AngleAxisToRotationMatrix(rvec, ceres::RowMajorAdapter3x3(refined.data()));
  result.rotation = refined;
  result.translation = Eigen::Vector3d(tvec[0], tvec[1], tvec[2]);
  result.rms = LaserRms(observations, joint, boards, result.rotation, result.translation, rows);
  PALLETDOCK_RETURN_IF_ERROR(
      ExtrinsicCovariance(&problem, summary, rvec, tvec, &result.covariance));
  return result;
}

}  // namespace palletdock
