#ifndef PALLETDOCK_SERVER_SERVICE_PARTS_H_
#define PALLETDOCK_SERVER_SERVICE_PARTS_H_

#include "core/localize/localizer.h"
#include "server/call_ledger.h"
#include "server/image_memory_budget.h"
#include "server/metrics_sink.h"
#include "server/rate_limiter.h"
#include "server/server_options.h"
#include "server/session_registry.h"
#include "server/work_pool.h"

namespace palletdock::server {

// What the handlers of palletdock.v1.Palletdock share, owned by the server
// (PalletdockServer) and the service; a handler is made per call with it.
struct ServiceParts {
  const ServerOptions* options = nullptr;
  WorkPool* pool = nullptr;
  SessionRegistry* sessions = nullptr;
  TruckLimits* truck_limits = nullptr;
  MetricsSink* metrics = nullptr;
  CallLedger* ledger = nullptr;
  // Decoded images of every Dock stream (limits.max_image_memory_bytes).
  ImageMemoryBudget* image_budget = nullptr;
  // The dockings' localizer: the server's options, checked once at start
  // (Localize calls carry options of their own and make theirs).
  const Localizer* docking_localizer = nullptr;
};

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_SERVICE_PARTS_H_
