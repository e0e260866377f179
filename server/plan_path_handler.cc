#include "server/plan_path_handler.h"

#include <memory>
#include <utility>

#include "server/cancellation_status.h"

namespace palletdock::server {

void PlanPathHandler::OnRequest(const v1::PlanPathCall& request) {
  StatusOr<PlanJob> prepared = PreparePlanJob(request, *parts().options);
  if (!prepared.ok()) {
    Finish(prepared.status());
    return;
  }
  auto job = std::make_shared<const PlanJob>(std::move(prepared).value());
  RunOnPoolThen<StatusOr<v1::PlanPathReply>>(
      parts().pool, call()->cancelled(),
      [job](const std::function<bool()>&) { return SolvePlanJob(*job); },
      [this](PoolOutcome<StatusOr<v1::PlanPathReply>> outcome) { Answer(std::move(outcome)); });
}

void PlanPathHandler::Answer(PoolOutcome<StatusOr<v1::PlanPathReply>> outcome) {
  if (!outcome.status.ok()) {
    Finish(outcome.status);
    return;
  }
  if (outcome.cancelled) {
    Finish(CancellationStatus(context()->deadline()));
    return;
  }
  MetricsSink* metrics = parts().metrics;
  if (!outcome.result->ok()) {
    metrics->Increment("palletdock_plans_total", {{"outcome", "error"}});
    Finish(outcome.result->status());
    return;
  }
  const v1::PlanPathReply& reply = **outcome.result;
  const char* label = reply.feasible() ? "planned" : "infeasible";
  metrics->Increment("palletdock_plans_total", {{"outcome", label}});
  log().emplace_back("outcome", label);
  if (!reply.feasible()) log().emplace_back("reason", reply.reason());
  log().emplace_back("queue_ms", Millis(outcome.queue_seconds));
  Send(reply);
  Finish(grpc::Status::OK);
}

}  // namespace palletdock::server
