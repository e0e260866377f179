#ifndef PALLETDOCK_CORE_PLANNING_PATH_SOLVER_H_
#define PALLETDOCK_CORE_PLANNING_PATH_SOLVER_H_

#include <string>

#include "core/common/status.h"
#include "core/planning/curvature_segment.h"
#include "core/planning/path.h"
#include "core/planning/posture.h"
#include "core/planning/segment_newton.h"
#include "core/planning/vehicle_limits.h"

namespace palletdock {

struct PathSolverOptions {
  // Newton convergence, far tighter than acceptance so the quadrature, not
  // the iteration, bounds the error.
  SegmentNewtonOptions newton;
  // A solution is re-integrated from the caller's start (through the path's
  // own (a, b, c, d) form, not the solver's knot form) and must land this
  // close to the goal, or it is not returned.
  double acceptance_position_tolerance = 1e-5;  // metres
  double acceptance_heading_tolerance = 1e-5;   // radians
  // The end curvature's own tolerance (1/m): curvature is not an angle, so it
  // is not held to the heading's tolerance.
  double acceptance_curvature_tolerance = 1e-5;  // 1/m
  // Goals nearer than this are degenerate: the direction to them is noise.
  double min_distance = 0.01;   // metres
  double max_distance = 100.0;  // metres
  // Longer paths than this times the start-goal distance are detours, not
  // docking paths (they appear as spurious Newton roots).
  double max_length_ratio = 3.0;
  // When no single cubic reaches the goal within the limits, try two cubics
  // through a via posture (De Cecco's extension of the converging set).
  bool allow_two_segments = true;
  // Seed Newton from the precomputed table (InitialGuessTable::Default()).
  bool use_lookup_table = true;
  VehicleLimits limits;

  bool IsValid(std::string* error) const;
};

// How a solve went, Ceres-Summary style.
struct PathSolveSummary {
  // Which seed converged: "warm start", "lookup table", "heuristic",
  // "heuristic, length x1.6", ..., or "two segments via ..." for the fallback.
  std::string method;
  int starts_tried = 0;
  int newton_iterations = 0;
  // Re-integrated end minus goal (set when a path is returned).
  double position_error = 0.0;   // metres
  double heading_error = 0.0;    // radians
  double curvature_error = 0.0;  // 1/m
};

// Whether a re-integrated path's end errors (`summary`'s position, heading and
// curvature errors) are within the options' acceptance tolerances, each
// against its own: metres, radians, 1/m.
bool WithinAcceptance(const PathSolveSummary& summary, const PathSolverOptions& options);

// The two-point boundary value problem of PC-Sliding: a curvature-continuous
// forward path from a start posture to a goal posture (x, y, theta and
// kappa all matched), within the vehicle limits.
//
// Strategy (Kelly & Nagy 2002; convergence extended as in De Cecco 2007):
// damped Newton with the analytic Jacobian from several seeds in turn — a
// caller's warm start, the lookup table, the small-angle heuristic and the
// heuristic with longer and shorter lengths — keeping the first root that is
// short enough, within the limits and verified by re-integration. If none,
// two cubic segments through a via posture (behind the goal on its approach
// line, or on the chord). Nothing found is reported as infeasible with the
// most informative reason met; a path is never returned unverified.
class PathSolver {
 public:
  explicit PathSolver(PathSolverOptions options = {});

  const PathSolverOptions& options() const { return options_; }

  // Errors: InvalidArgument for bad input or options (the message names the
  // field), FailedPrecondition "infeasible: ..." when no path within the
  // limits reaches the goal.
  StatusOr<Path> Solve(const Posture& start, const Posture& goal,
                       PathSolveSummary* summary = nullptr) const;

  // As Solve, trying `warm_start` first: a single segment that solved a
  // nearby problem from this start (the controller's previous re-plan).
  StatusOr<Path> Solve(const Posture& start, const Posture& goal,
                       const CurvatureSegment& warm_start,
                       PathSolveSummary* summary = nullptr) const;

 private:
  StatusOr<Path> SolveInternal(const Posture& start, const Posture& goal,
                               const CurvatureSegment* warm_start, PathSolveSummary* summary) const;
  // One cubic from start to goal; infeasibility reasons go to `reason`.
  StatusOr<Path> SolveOneSegment(const Posture& start, const Posture& goal,
                                 const CurvatureSegment* warm_start, PathSolveSummary* summary,
                                 std::string* reason) const;
  // Re-integrates and compares with the goal; fills the summary's errors.
  bool Verify(const Path& path, const Posture& goal, PathSolveSummary* summary) const;

  PathSolverOptions options_;
};

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_PLANNING_PATH_SOLVER_H_
