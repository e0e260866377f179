#include "server/palletdock_service.h"

#include <memory>

#include "server/dock_handler.h"
#include "server/localize_handler.h"
#include "server/plan_path_handler.h"

namespace palletdock::server {

PalletdockService::PalletdockService(const ServerOptions* options, WorkPool* pool,
                                     SessionRegistry* sessions, TruckLimits* truck_limits,
                                     MetricsSink* metrics)
    : ledger_(options, truck_limits, metrics),
      image_budget_(options->limits.max_image_memory_bytes, metrics),
      docking_localizer_(options->localizer),
      parts_{options, pool,     sessions,       truck_limits,
             metrics, &ledger_, &image_budget_, &docking_localizer_} {}

void PalletdockService::Start(grpc::ServerCompletionQueue* queue) {
  localize_ = {
      [this](grpc::ServerContext* context, grpc::ByteBuffer* request,
             UnaryRpc::Responder* responder, grpc::ServerCompletionQueue* queue,
             void* tag) { RequestLocalize(context, request, responder, queue, queue, tag); },
      [this](RpcCall* call) { return std::make_unique<LocalizeHandler>(parts_, call); }, &ledger_,
      queue};
  plan_path_ = {
      [this](grpc::ServerContext* context, grpc::ByteBuffer* request,
             UnaryRpc::Responder* responder, grpc::ServerCompletionQueue* queue,
             void* tag) { RequestPlanPath(context, request, responder, queue, queue, tag); },
      [this](RpcCall* call) { return std::make_unique<PlanPathHandler>(parts_, call); }, &ledger_,
      queue};
  dock_ = {[this](grpc::ServerContext* context, StreamRpc::Stream* stream,
                  grpc::ServerCompletionQueue* queue,
                  void* tag) { RequestDock(context, stream, queue, queue, tag); },
           [this](RpcCall* call) { return std::make_unique<DockHandler>(parts_, call); }, &ledger_,
           queue};
  UnaryRpc::Await(&localize_);
  UnaryRpc::Await(&plan_path_);
  StreamRpc::Await(&dock_);
}

}  // namespace palletdock::server
