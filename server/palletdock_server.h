#ifndef PALLETDOCK_SERVER_PALLETDOCK_SERVER_H_
#define PALLETDOCK_SERVER_PALLETDOCK_SERVER_H_

#include <grpcpp/grpcpp.h>

#include <memory>
#include <string>

#include "core/common/status.h"
#include "server/event_loop.h"
#include "server/fd_limit_watch.h"
#include "server/fleet_page.h"
#include "server/health_service.h"
#include "server/http_endpoint.h"
#include "server/palletdock_service.h"
#include "server/process_metrics.h"
#include "server/prometheus_metrics.h"
#include "server/rate_limiter.h"
#include "server/server_options.h"
#include "server/session_registry.h"
#include "server/work_pool.h"

namespace palletdock::server {

// palletdockd as an object: the gRPC server (Palletdock service, health
// checking, reflection), the event loop its calls run on, the work pool, the
// truck sessions and the /metrics endpoint.
class PalletdockServer {
 public:
  // Binds both addresses, each refusing one in use (no port sharing with
  // SO_REUSEPORT). Failures are kFailedPrecondition naming the address.
  static StatusOr<std::unique_ptr<PalletdockServer>> Start(const ServerOptions& options);

  ~PalletdockServer();

  // The bound gRPC address and metrics port (useful with port 0); the
  // metrics port is 0 when /metrics is disabled.
  const std::string& address() const { return address_; }
  int metrics_port() const { return metrics_port_; }

  // Stops accepting calls, marks health NOT_SERVING, and gives in-flight calls
  // and streams `drain_seconds` to finish (new calls get UNAVAILABLE), then
  // cancels what is left. Returns once
  // every call has ended.
  void Shutdown(double drain_seconds);

 private:
  explicit PalletdockServer(const ServerOptions& options);

  const ServerOptions options_;
  PrometheusMetrics metrics_;
  WorkPool pool_;
  SessionRegistry sessions_;
  TruckLimits truck_limits_;
  PalletdockService service_;
  EventLoop loop_;
  HealthService health_;
  std::shared_ptr<ProcessMetrics> process_metrics_ = std::make_shared<ProcessMetrics>();
  // Declared before http_, so that it outlives the listener's threads.
  std::unique_ptr<FleetPage> fleet_page_;
  std::unique_ptr<HttpEndpoint> http_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<FdLimitWatch> fd_watch_;
  std::string address_;
  int metrics_port_ = 0;
  bool shut_down_ = false;
};

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_PALLETDOCK_SERVER_H_
