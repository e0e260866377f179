#ifndef PALLETDOCK_SERVER_PLAN_PATH_HANDLER_H_
#define PALLETDOCK_SERVER_PLAN_PATH_HANDLER_H_

#include "palletdock/v1/palletdock_service.pb.h"
#include "server/plan_path_job.h"
#include "server/pool_call.h"
#include "server/rpc_handler.h"

namespace palletdock::server {

// The PlanPath RPC, one handler per call: validate (PreparePlanJob), solve
// on the work pool (SolvePlanJob). Planning takes milliseconds and is not
// interrupted: a call cancelled while it plans gets its answer discarded,
// one cancelled before never plans.
class PlanPathHandler final : public RpcHandler<v1::PlanPathCall, v1::PlanPathReply> {
 public:
  PlanPathHandler(const ServiceParts& parts, RpcCall* call) : RpcHandler("PlanPath", parts, call) {}

 protected:
  void OnRequest(const v1::PlanPathCall& request) override;

 private:
  // The plan's outcome (on the worker): the reply, or the error.
  void Answer(PoolOutcome<StatusOr<v1::PlanPathReply>> outcome);
};

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_PLAN_PATH_HANDLER_H_
