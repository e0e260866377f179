#include "server/plan_path_job.h"

#include <chrono>
#include <cmath>
#include <string>

#include "core/planning/docking_goal.h"
#include "core/planning/path_solver.h"
#include "proto/convert/path_adapter.h"
#include "proto/convert/pose_adapter.h"
#include "proto/convert/vehicle_adapter.h"

namespace palletdock::server {

StatusOr<PlanJob> PreparePlanJob(const v1::PlanPathCall& call, const ServerOptions& options) {
  PlanJob job;
  job.solver = options.docking.planner;
  job.velocity = options.docking.controller.velocity;
  job.docking = options.docking.goal;
  if (!call.has_start()) return Status::InvalidArgument("start: missing");
  StatusOr<Posture> start = PostureFromProto(call.start());
  if (!start.ok()) return start.status().WithPrefix("start.");
  if (!start->IsFinite()) return Status::InvalidArgument("start: must be finite");
  job.start = *start;
  switch (call.target_case()) {
    case v1::PlanPathCall::kGoal: {
      StatusOr<Posture> goal = PostureFromProto(call.goal());
      if (!goal.ok()) return goal.status().WithPrefix("goal.");
      if (!goal->IsFinite()) return Status::InvalidArgument("goal: must be finite");
      job.goal = *goal;
      break;
    }
    case v1::PlanPathCall::kPallet: {
      StatusOr<Pose2d> pallet = PoseFromProto(call.pallet());
      if (!pallet.ok()) return pallet.status().WithPrefix("pallet.");
      if (!pallet->IsFinite()) return Status::InvalidArgument("pallet: must be finite");
      job.pallet = *pallet;
      break;
    }
    case v1::PlanPathCall::TARGET_NOT_SET:
      return Status::InvalidArgument("goal: missing (give goal or pallet)");
  }
  PALLETDOCK_RETURN_IF_ERROR(
      ApplyVehicleParameters(call.vehicle(), "vehicle", &job.solver.limits, &job.velocity));
  // An infeasible answer names the limit where this call's value came from
  // (docs/api.md): the request's field, else the server's config key.
  VehicleLimits& limits = job.solver.limits;
  limits.max_curvature_name = call.vehicle().has_max_curvature()
                                  ? "the request's vehicle.max_curvature"
                                  : "the server's planner.max_curvature";
  limits.max_curvature_rate_name = call.vehicle().has_max_curvature_rate()
                                       ? "the request's vehicle.max_curvature_rate"
                                       : "the server's planner.max_curvature_rate";
  if (call.has_sample_step()) {
    if (!(std::isfinite(call.sample_step()) && call.sample_step() >= 0.001))
      return Status::InvalidArgument("sample_step: must be at least 0.001 m");
    job.sample_step = call.sample_step();
  }
  if (call.has_standoff()) job.docking.standoff = call.standoff();
  if (call.has_final_approach_length())
    job.docking.final_approach_length = call.final_approach_length();
  if (std::string error; !job.docking.IsValid(&error))
    return Status::InvalidArgument(error.substr(error.find('.') + 1));  // "standoff: ..."
  if (std::string error; !job.solver.IsValid(&error))
    return Status::InvalidArgument("vehicle: " + error);
  if (std::string error; !job.velocity.IsValid(&error))
    return Status::InvalidArgument("vehicle: " + error);
  return job;
}

StatusOr<v1::PlanPathReply> SolvePlanJob(const PlanJob& job) {
  const auto started = std::chrono::steady_clock::now();
  const PathSolver solver(job.solver);
  PathSolveSummary summary;
  Posture goal;
  StatusOr<Path> path = Status::Internal("no target");
  if (job.goal) {
    goal = *job.goal;
    path = solver.Solve(job.start, goal, &summary);
  } else {
    StatusOr<DockingGoal> docking = ComputeDockingGoal(*job.pallet, job.docking);
    if (!docking.ok()) return docking.status();
    goal = docking->entry;
    path = PlanDockingPath(solver, job.start, *docking);
  }
  v1::PlanPathReply reply;
  if (!path.ok()) {
    if (path.status().code() != StatusCode::kFailedPrecondition) return path.status();
    reply.set_feasible(false);
    reply.set_reason(path.status().message());
  } else {
    StatusOr<VelocityProfile> profile = VelocityProfile::Compute(*path, job.velocity);
    if (!profile.ok()) return profile.status();
    reply.set_feasible(true);
    reply.set_method(summary.method);
    reply.set_newton_iterations(summary.newton_iterations);
    *reply.mutable_path() = PathToProto(*path, goal, job.sample_step, &*profile);
  }
  reply.set_elapsed_seconds(
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
  return reply;
}

}  // namespace palletdock::server
