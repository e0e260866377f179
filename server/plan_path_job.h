#ifndef PALLETDOCK_SERVER_PLAN_PATH_JOB_H_
#define PALLETDOCK_SERVER_PLAN_PATH_JOB_H_

#include <optional>

#include "core/common/status.h"
#include "core/geometry/pose2d.h"
#include "core/planning/docking_goal.h"
#include "core/planning/path_solver.h"
#include "core/planning/posture.h"
#include "core/planning/vehicle_limits.h"
#include "core/planning/velocity_profile.h"
#include "palletdock/v1/palletdock_service.pb.h"
#include "server/server_options.h"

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

// Plans the job (PathSolver or, for a pallet, PlanDockingPath to its
// docking goal) and adds the velocity profile. An infeasible goal is an
// answer (feasible = false and the reason), not an error status.
StatusOr<v1::PlanPathReply> SolvePlanJob(const PlanJob& job);

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_PLAN_PATH_JOB_H_
