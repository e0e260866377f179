#include "core/planning/path_solver.h"

#include <cmath>
#include <cstdio>
#include <utility>
#include <vector>

#include "core/common/option_checks.h"
#include "core/common/option_range.h"
#include "core/geometry/angle.h"
#include "core/planning/initial_guess_table.h"

namespace palletdock {
namespace {

Status CheckPostureFinite(const Posture& p, const std::string& name) {
  if (!std::isfinite(p.x)) return Status::InvalidArgument(name + ".x: not a finite number");
  if (!std::isfinite(p.y)) return Status::InvalidArgument(name + ".y: not a finite number");
  if (!std::isfinite(p.theta)) return Status::InvalidArgument(name + ".theta: not a finite number");
  if (!std::isfinite(p.kappa)) return Status::InvalidArgument(name + ".kappa: not a finite number");
  return Status::Ok();
}

std::string Format(const char* format, double a, double b) {
  char buffer[192];
  std::snprintf(buffer, sizeof(buffer), format, a, b);
  return buffer;
}

// "infeasible: start.kappa 5 1/m exceeds limits.max_curvature 3 1/m", the
// limit by its name in `limits`.
std::string ExceedsCurvatureLimit(const char* posture, double kappa, const VehicleLimits& limits) {
  char buffer[320];
  std::snprintf(buffer, sizeof(buffer), "infeasible: %s.kappa %.4g 1/m exceeds %s %.4g 1/m",
                posture, kappa, limits.max_curvature_name, limits.max_curvature);
  return buffer;
}

// Infeasibility reasons by how much they tell the caller: a limit violated by
// a converged root (relax that limit) over a detour over no convergence.
enum ReasonRank { kNoConvergence = 1, kUnverified, kDetour, kLimit };

struct Reason {
  int rank = 0;
  std::string message;
  void Note(int candidate_rank, const std::string& candidate) {
    if (candidate_rank > rank) {
      rank = candidate_rank;
      message = candidate;
    }
  }
};

struct Seed {
  KnotGuess guess;
  const char* method;
};

}  // namespace

bool PathSolverOptions::IsValid(std::string* error) const {
  std::string sub;
  if (!newton.IsValid(&sub)) return OptionError(error, sub);
  if (!limits.IsValid(&sub)) return OptionError(error, sub);
  using R = OptionRange;
  if (!CheckOptionRange("acceptance_position_tolerance", acceptance_position_tolerance,
                        R::Above(0, "m"), error) ||
      !CheckOptionRange("acceptance_heading_tolerance", acceptance_heading_tolerance,
                        R::Above(0, "rad"), error) ||
      !CheckOptionRange("acceptance_curvature_tolerance", acceptance_curvature_tolerance,
                        R::Above(0, "1/m"), error) ||
      !CheckOptionRange("min_distance", min_distance, R::Above(0, "m"), error))
    return false;
  if (!(std::isfinite(max_distance) && max_distance > min_distance))
    return OptionError(error, "max_distance: must be finite and above min_distance");
  return CheckOptionRange("max_length_ratio", max_length_ratio, R::AtLeast(1), error);
}

PathSolver::PathSolver(PathSolverOptions options) : options_(std::move(options)) {}

StatusOr<Path> PathSolver::Solve(const Posture& start, const Posture& goal,
                                 PathSolveSummary* summary) const {
  return SolveInternal(start, goal, nullptr, summary);
}

StatusOr<Path> PathSolver::Solve(const Posture& start, const Posture& goal,
                                 const CurvatureSegment& warm_start,
                                 PathSolveSummary* summary) const {
  return SolveInternal(start, goal, &warm_start, summary);
}

StatusOr<Path> PathSolver::SolveInternal(const Posture& start, const Posture& goal,
                                         const CurvatureSegment* warm_start,
                                         PathSolveSummary* summary) const {
  PathSolveSummary local_summary;
  if (summary == nullptr) summary = &local_summary;
  *summary = PathSolveSummary{};
  std::string error;
  if (!options_.IsValid(&error)) return Status::InvalidArgument("planner options: " + error);
  PALLETDOCK_RETURN_IF_ERROR(CheckPostureFinite(start, "start"));
  PALLETDOCK_RETURN_IF_ERROR(CheckPostureFinite(goal, "goal"));
  const double distance = std::hypot(goal.x - start.x, goal.y - start.y);
  if (distance < options_.min_distance)
    return Status::InvalidArgument(
        Format("goal: %.4g m from the start, nearer than min_distance %.4g m (degenerate goal)",
               distance, options_.min_distance));
  if (distance > options_.max_distance)
    return Status::InvalidArgument(
        Format("goal: %.4g m from the start, farther than max_distance %.4g m", distance,
               options_.max_distance));
  const double max_kappa = options_.limits.max_curvature;
  if (std::abs(start.kappa) > max_kappa)
    return Status::FailedPrecondition(ExceedsCurvatureLimit("start", start.kappa, options_.limits));
  if (std::abs(goal.kappa) > max_kappa)
    return Status::FailedPrecondition(ExceedsCurvatureLimit("goal", goal.kappa, options_.limits));

  std::string reason;
  StatusOr<Path> single = SolveOneSegment(start, goal, warm_start, summary, &reason);
  if (single.ok() || !options_.allow_two_segments) {
    if (!single.ok()) return Status::FailedPrecondition(reason);
    return single;
  }

  // Via postures, most natural first: on the goal's approach line (the path
  // then ends with a gentle segment onto it), then on the chord.
  const double psi = std::atan2(goal.y - start.y, goal.x - start.x);
  const double mid_heading = std::atan2(std::sin(start.theta) + std::sin(goal.theta),
                                        std::cos(start.theta) + std::cos(goal.theta));
  struct Via {
    Posture posture;
    const char* name;
  };
  std::vector<Via> vias;
  for (double back : {0.4, 0.25, 0.6}) {
    vias.push_back({{goal.x - back * distance * std::cos(goal.theta),
                     goal.y - back * distance * std::sin(goal.theta), goal.theta, 0.0},
                    "two segments via the goal's approach line"});
  }
  const double mx = 0.5 * (start.x + goal.x), my = 0.5 * (start.y + goal.y);
  vias.push_back({{mx, my, psi, 0.0}, "two segments via the chord midpoint"});
  vias.push_back({{mx, my, mid_heading, 0.0}, "two segments via the chord midpoint"});
  vias.push_back({{start.x + 0.3 * distance * std::cos(start.theta),
                   start.y + 0.3 * distance * std::sin(start.theta), start.theta, 0.0},
                  "two segments via the start's heading line"});
  for (const Via& via : vias) {
    if (std::hypot(via.posture.x - start.x, via.posture.y - start.y) < options_.min_distance ||
        std::hypot(goal.x - via.posture.x, goal.y - via.posture.y) < options_.min_distance)
      continue;
    std::string ignored;
    PathSolveSummary first_summary, second_summary;
    StatusOr<Path> first = SolveOneSegment(start, via.posture, nullptr, &first_summary, &ignored);
    summary->starts_tried += first_summary.starts_tried;
    summary->newton_iterations += first_summary.newton_iterations;
    if (!first.ok()) continue;
    StatusOr<Path> second = SolveOneSegment(first->End(), goal, nullptr, &second_summary, &ignored);
    summary->starts_tried += second_summary.starts_tried;
    summary->newton_iterations += second_summary.newton_iterations;
    if (!second.ok()) continue;
    Path path(start, {first->segments().front(), second->segments().front()});
    if (path.Length() > options_.max_length_ratio * distance) continue;
    if (!Verify(path, goal, summary)) continue;
    summary->method = via.name;
    return path;
  }
  return Status::FailedPrecondition(reason + " (two-segment fallback found no path either)");
}

StatusOr<Path> PathSolver::SolveOneSegment(const Posture& start, const Posture& goal,
                                           const CurvatureSegment* warm_start,
                                           PathSolveSummary* summary, std::string* reason) const {
  const Eigen::Vector2d rel = start.pose().InverseTransform({goal.x, goal.y});
  SegmentProblem problem;
  problem.start_kappa = start.kappa;
  problem.x = rel.x();
  problem.y = rel.y();
  problem.theta = NormalizeAngle(goal.theta - start.theta);
  problem.kappa = goal.kappa;
  const double distance = rel.norm();

  std::vector<Seed> seeds;
  if (warm_start != nullptr && warm_start->IsFinite() && warm_start->length > 0.0) {
    seeds.push_back({{warm_start->Curvature(warm_start->length / 3.0),
                      warm_start->Curvature(2.0 * warm_start->length / 3.0), warm_start->length},
                     "warm start"});
  }
  if (options_.use_lookup_table) {
    if (auto guess = InitialGuessTable::Default().Lookup(problem)) {
      seeds.push_back({*guess, "lookup table"});
    }
  }
  const KnotGuess heuristic = HeuristicGuess(problem);
  seeds.push_back({heuristic, "heuristic"});
  // Longer seeds reach the wide S-bends and hooks, shorter ones the goals
  // nearly straight ahead whose heuristic length overshoots.
  constexpr std::pair<double, const char*> kScaled[] = {{1.6, "heuristic, length x1.6"},
                                                        {0.8, "heuristic, length x0.8"},
                                                        {2.4, "heuristic, length x2.4"}};
  for (const auto& [factor, name] : kScaled) {
    KnotGuess g = heuristic;
    g.length *= factor;
    g.k1 /= factor;
    g.k2 /= factor;
    seeds.push_back({g, name});
  }

  Reason best_reason;
  for (const Seed& seed : seeds) {
    ++summary->starts_tried;
    const SegmentNewtonResult r = SolveSegmentNewton(problem, seed.guess, options_.newton);
    summary->newton_iterations += r.iterations;
    if (!r.converged) {
      best_reason.Note(kNoConvergence, "infeasible: no seed converged to a single-cubic path");
      continue;
    }
    if (r.solution.length > options_.max_length_ratio * distance) {
      best_reason.Note(
          kDetour, Format("infeasible: the only paths found are detours (%.3g m for a %.3g m goal)",
                          r.solution.length, distance));
      continue;
    }
    Path path(start, {SegmentFromKnots(problem, r.solution)});
    if (Status limits = CheckVehicleLimits(path, options_.limits); !limits.ok()) {
      best_reason.Note(kLimit, limits.message());
      continue;
    }
    if (!Verify(path, goal, summary)) {
      best_reason.Note(kUnverified,
                       "infeasible: converged paths failed verification by re-integration");
      continue;
    }
    summary->method = seed.method;
    return path;
  }
  *reason = best_reason.message;
  return Status::FailedPrecondition(*reason);
}

bool PathSolver::Verify(const Path& path, const Posture& goal, PathSolveSummary* summary) const {
  const Posture end = path.End();
  summary->position_error = std::hypot(end.x - goal.x, end.y - goal.y);
  summary->heading_error = std::abs(AngleDifference(end.theta, goal.theta));
  summary->curvature_error = std::abs(end.kappa - goal.kappa);
  return WithinAcceptance(*summary, options_);
}

bool WithinAcceptance(const PathSolveSummary& summary, const PathSolverOptions& options) {
  return summary.position_error <= options.acceptance_position_tolerance &&
         summary.heading_error <= options.acceptance_heading_tolerance &&
         summary.curvature_error <= options.acceptance_curvature_tolerance;
}

}  // namespace palletdock
