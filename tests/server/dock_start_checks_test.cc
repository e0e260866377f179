#include "server/dock_start_checks.h"

#include <gtest/gtest.h>

#include "core/planning/path_solver.h"
#include "proto/convert/pose_adapter.h"

namespace palletdock::server {
namespace {

v1::DockStart StartFacing(double x, double y, double theta) {
  v1::DockStart start;
  start.set_truck_id("truck-1");
  *start.mutable_pallet_prior() = PoseToProto({x, y, theta});
  return start;
}

// The planner's message for a goal it cannot reach: a U-turn within 0.42 m
// needs |kappa| of about 7.5 1/m, far above any forklift's limit.
std::string InfeasibleReason(const DockStartParams& params) {
  PathSolverOptions options;
  options.limits = params.session.limits;
  const StatusOr<Path> path = PathSolver(options).Solve({0, 0, 0, 0}, {0.3, 0.3, 3.1, 0.0});
  EXPECT_FALSE(path.ok());
  return path.ok() ? "" : path.status().message();
}

TEST(DockStartChecksTest, ANoPathAbortNamesTheServersKeyOrTheStartsField) {
  const ServerOptions options;
  StatusOr<DockStartParams> params = PrepareDockStart(StartFacing(3.0, 0.0, 0.0), options);
  ASSERT_TRUE(params.ok()) << params.status().ToString();
  std::string reason = InfeasibleReason(*params);
  EXPECT_NE(reason.find("the server's planner.max_curvature"), std::string::npos) << reason;
  EXPECT_EQ(reason.find("limits."), std::string::npos) << reason;

  v1::DockStart start = StartFacing(3.0, 0.0, 0.0);
  start.mutable_vehicle()->set_max_curvature(2.0);
  params = PrepareDockStart(start, options);
  ASSERT_TRUE(params.ok()) << params.status().ToString();
  reason = InfeasibleReason(*params);
  EXPECT_NE(reason.find("the start's vehicle.max_curvature 2 1/m"), std::string::npos) << reason;
}

}  // namespace
}  // namespace palletdock::server
