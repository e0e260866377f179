#ifndef PALLETDOCK_SERVER_PALLETDOCK_SERVICE_H_
#define PALLETDOCK_SERVER_PALLETDOCK_SERVICE_H_

#include <grpcpp/grpcpp.h>

#include "palletdock/v1/palletdock_service.grpc.pb.h"
#include "server/call_ledger.h"
#include "server/image_memory_budget.h"
#include "server/metrics_sink.h"
#include "server/rate_limiter.h"
#include "server/server_options.h"
#include "server/service_parts.h"
#include "server/session_registry.h"
#include "server/stream_rpc.h"
#include "server/unary_rpc.h"
#include "server/work_pool.h"

namespace palletdock::server {

// The async service of palletdock.v1.Palletdock: every method asked for raw
// (the handlers parse), so that no method has a synchronous handler.
using PalletdockAsyncService =
    v1::Palletdock::WithRawMethod_Localize<v1::Palletdock::WithRawMethod_PlanPath<
        v1::Palletdock::WithRawMethod_Dock<v1::Palletdock::Service>>>;

// palletdock.v1.Palletdock on one RPC model: all three RPCs are async calls
// on the event loop's completion queue (UnaryRpc for Localize and PlanPath,
// StreamRpc for Dock), each served by a handler made for the call
// (LocalizeHandler, PlanPathHandler, DockHandler, on the RpcHandler base);
// the heavy work goes to the work pool. What every call shares (drain,
// admission, count, log line) is the CallLedger's. See docs/design.md for
// why this model rather than gRPC's callback API.
class PalletdockService final : public PalletdockAsyncService {
 public:
  // All must outlive the service.
  PalletdockService(const ServerOptions* options, WorkPool* pool, SessionRegistry* sessions,
                    TruckLimits* truck_limits, MetricsSink* metrics);

  // Asks for the first call of each RPC on `queue`, the event loop's; every
  // arrival asks for the next.
  void Start(grpc::ServerCompletionQueue* queue);

  // From now on new calls get UNAVAILABLE; waits up to `seconds` for the
  // calls and streams in flight to end. True when they all did.
  bool Drain(double seconds) { return ledger_.Drain(seconds); }

  // No call is asked for any more: before the server shuts down.
  void StopReceiving() { ledger_.StopReceiving(); }

  // Waits up to `seconds` until every call object is gone (after the
  // server's Shutdown and the pool's Stop): then the event loop may stop.
  bool WaitCallsGone(double seconds) { return ledger_.WaitCallsGone(seconds); }

 private:
  CallLedger ledger_;
  ImageMemoryBudget image_budget_;
  const Localizer docking_localizer_;
  const ServiceParts parts_;
  UnaryRpc::Method localize_;
  UnaryRpc::Method plan_path_;
  StreamRpc::Method dock_;
};

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_PALLETDOCK_SERVICE_H_
