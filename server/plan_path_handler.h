#ifndef PALLETDOCK_SERVER_PLAN_PATH_HANDLER_H_
#define PALLETDOCK_SERVER_PLAN_PATH_HANDLER_H_

#include <grpcpp/grpcpp.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <optional>
#include <string>

#include "core/common/status.h"
#include "core/geometry/pose2d.h"
#include "core/planning/docking_goal.h"
#include "core/planning/path_solver.h"
#include "core/planning/posture.h"
#include "core/planning/vehicle_limits.h"
#include "core/planning/velocity_profile.h"
#include "palletdock/v1/palletdock_service.pb.h"
#include "server/log.h"
#include "server/metrics_sink.h"
#include "server/server_options.h"
#include "server/unary_done.h"
#include "server/work_pool.h"

namespace palletdock::server {

// A PlanPath call translated and validated: what the solver needs.
struct PlanJob {
  Posture start;
  std::optional<Posture> goal;
  std::optional<Pose2d> pallet;
  PathSolverOptions solver;
  VelocityProfileOptions velocity;
  DockingGoalOptions docking;
  double sample_step = 0.05;  // m
};

// Every field of the call checked and translated over the server's defaults;
// errors are InvalidArgument naming the field ("start.kappa: missing").
StatusOr<PlanJob> PreparePlanJob(const v1::PlanPathCall& call, const ServerOptions& options);

// The PlanPath RPC: validate, solve on the work pool (PathSolver or, for a
// pallet, PlanDockingPath to its docking goal), add the velocity profile.
// An infeasible goal is an answer (feasible = false and the reason), not an
// error status.
class PlanPathHandler {
 public:
  // All must outlive the handler.
  PlanPathHandler(const ServerOptions* options, WorkPool* pool, MetricsSink* metrics);

  // Validates `call` here and plans on the pool; `done` runs exactly once,
  // here (bad input, full queue) or on the worker, after `reply` is filled.
  // Planning takes milliseconds and is not interrupted: a call cancelled
  // while it plans gets its answer discarded, one cancelled before never
  // plans.
  void Start(const v1::PlanPathCall& call, v1::PlanPathReply* reply,
             std::shared_ptr<const std::atomic<bool>> cancelled,
             std::chrono::system_clock::time_point deadline, UnaryDone done) const;

 private:
  const ServerOptions* options_;
  WorkPool* pool_;
  MetricsSink* metrics_;
};

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_PLAN_PATH_HANDLER_H_
