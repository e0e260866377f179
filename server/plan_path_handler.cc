#include "server/plan_path_handler.h"

#include <chrono>
#include <cmath>
#include <memory>
#include <optional>

#include "core/planning/docking_goal.h"
#include "core/planning/path_solver.h"
#include "proto/convert/path_adapter.h"
#include "proto/convert/pose_adapter.h"
#include "proto/convert/vehicle_adapter.h"
#include "server/grpc_status.h"
#include "server/pool_call.h"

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

PlanPathHandler::PlanPathHandler(const ServerOptions* options, WorkPool* pool, MetricsSink* metrics)
    : options_(options), pool_(pool), metrics_(metrics) {}

void PlanPathHandler::Start(const v1::PlanPathCall& call, v1::PlanPathReply* reply,
                            std::shared_ptr<const std::atomic<bool>> cancelled,
                            std::chrono::system_clock::time_point deadline, UnaryDone done) const {
  StatusOr<PlanJob> prepared = PreparePlanJob(call, *options_);
  if (!prepared.ok()) {
    done(ToGrpcStatus(prepared.status()), {});
    return;
  }
  auto job = std::make_shared<const PlanJob>(std::move(prepared).value());

  using Answer = StatusOr<v1::PlanPathReply>;
  RunOnPoolThen<Answer>(
      pool_, std::move(cancelled),
      [job](const std::function<bool()>&) -> Answer {
        const auto started = std::chrono::steady_clock::now();
        const PathSolver solver(job->solver);
        PathSolveSummary summary;
        Posture goal;
        StatusOr<Path> path = Status::Internal("no target");
        if (job->goal) {
          goal = *job->goal;
          path = solver.Solve(job->start, goal, &summary);
        } else {
          StatusOr<DockingGoal> docking = ComputeDockingGoal(*job->pallet, job->docking);
          if (!docking.ok()) return docking.status();
          goal = docking->entry;
          path = PlanDockingPath(solver, job->start, *docking);
        }
        v1::PlanPathReply reply;
        if (!path.ok()) {
          if (path.status().code() != StatusCode::kFailedPrecondition) return path.status();
          reply.set_feasible(false);
          reply.set_reason(path.status().message());
        } else {
          StatusOr<VelocityProfile> profile = VelocityProfile::Compute(*path, job->velocity);
          if (!profile.ok()) return profile.status();
          reply.set_feasible(true);
          reply.set_method(summary.method);
          reply.set_newton_iterations(summary.newton_iterations);
          *reply.mutable_path() = PathToProto(*path, goal, job->sample_step, &*profile);
        }
        reply.set_elapsed_seconds(
            std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
        return reply;
      },
      [metrics = metrics_, reply, deadline, done = std::move(done)](PoolOutcome<Answer> outcome) {
        if (!outcome.status.ok()) {
          done(outcome.status, {});
          return;
        }
        if (outcome.cancelled) {
          done(CancellationStatus(deadline), {});
          return;
        }
        if (!outcome.result->ok()) {
          metrics->Increment("palletdock_plans_total", {{"outcome", "error"}});
          done(ToGrpcStatus(outcome.result->status()), {});
          return;
        }
        *reply = std::move(**outcome.result);
        metrics->Increment("palletdock_plans_total",
                           {{"outcome", reply->feasible() ? "planned" : "infeasible"}});
        LogFields log = {{"outcome", reply->feasible() ? "planned" : "infeasible"}};
        if (!reply->feasible()) log.emplace_back("reason", reply->reason());
        log.emplace_back("queue_ms", Millis(outcome.queue_seconds));
        done(grpc::Status::OK, std::move(log));
      });
}

}  // namespace palletdock::server
