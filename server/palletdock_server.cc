#include "server/palletdock_server.h"

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/resource_quota.h>

#include <chrono>
#include <exception>
#include <memory>
#include <opencv2/core/utility.hpp>
#include <utility>
#include <vector>

#include "core/localize/distance_field_cache.h"
#include "server/fd_limit_watch.h"
#include "server/listening_socket.h"
#include "server/log.h"
#include "server/metrics_page.h"
#include "server/tls_credentials.h"

namespace palletdock::server {
namespace {

// gRPC refuses messages beyond its receive limit with RESOURCE_EXHAUSTED
// before the handler sees them; leave room above limits.max_message_bytes so
// that moderately oversized requests reach the handler, which answers
// INVALID_ARGUMENT naming the limit.
constexpr int kReceiveSlackBytes = 1 << 20;

// After draining, what is left gets this long before gRPC cancels it.
constexpr auto kShutdownGrace = std::chrono::milliseconds(200);

std::string HostOf(const std::string& address) {
  const size_t colon = address.rfind(':');
  return colon == std::string::npos ? address : address.substr(0, colon);
}

// The event loop's threads (see EventLoop): a few more than this VM's 2
// cores, so that a longer step on one leaves the others to every stream.
constexpr int kEventLoopThreads = 4;

// How long the shutdown waits for the last calls' events after the server
// and the pool have stopped (they come within milliseconds).
constexpr double kLastEventsSeconds = 10.0;

int MaxGrpcThreads(const ServerOptions& options) {
  return options.limits.max_streams + 4 * options.EffectiveWorkers() + 16;
}

int Milliseconds(double seconds) { return static_cast<int>(seconds * 1000.0 + 0.5); }

// Max connection age and keepalive (ConnectionOptions).
void SetConnectionArguments(const ConnectionOptions& c, grpc::ServerBuilder* builder) {
  if (c.max_connection_age > 0.0) {
    builder->AddChannelArgument(GRPC_ARG_MAX_CONNECTION_AGE_MS, Milliseconds(c.max_connection_age));
    builder->AddChannelArgument(GRPC_ARG_MAX_CONNECTION_AGE_GRACE_MS,
                                Milliseconds(c.max_connection_age_grace));
  }
  builder->AddChannelArgument(GRPC_ARG_KEEPALIVE_TIME_MS, Milliseconds(c.keepalive_time));
  builder->AddChannelArgument(GRPC_ARG_KEEPALIVE_TIMEOUT_MS, Milliseconds(c.keepalive_timeout));
  // Clients may ping as often as every 10 s, also between calls (a truck
  // waiting for its next docking), without being told "too many pings".
  builder->AddChannelArgument(GRPC_ARG_KEEPALIVE_PERMIT_WITHOUT_CALLS, 1);
  builder->AddChannelArgument(GRPC_ARG_HTTP2_MIN_RECV_PING_INTERVAL_WITHOUT_DATA_MS, 10000);
  // gRPC's default gives a connection that never sends its preface 120 s.
  builder->AddChannelArgument(GRPC_ARG_SERVER_HANDSHAKE_TIMEOUT_MS,
                              Milliseconds(c.handshake_timeout));
}

}  // namespace

PalletdockServer::PalletdockServer(const ServerOptions& options)
    : options_(options),
      metrics_(PROJECT_VERSION),
      pool_(options_.EffectiveWorkers(), options_.EffectiveQueueCapacity(), &metrics_,
            {options_.expensive_lane.threads, options_.expensive_lane.queue_capacity}),
      // Resumes waiting for an old stream hold loop threads: two stay free.
      sessions_(options_.limits.max_streams, options_.dock_streams.resume_grace,
                options_.dock_streams.idle_timeout, &metrics_, kEventLoopThreads - 2),
      truck_limits_(options_.rate_limits.requests, options_.rate_limits.stream_messages),
      service_(&options_, &pool_, &sessions_, &truck_limits_, &metrics_),
      loop_(kEventLoopThreads) {}

StatusOr<std::unique_ptr<PalletdockServer>> PalletdockServer::Start(const ServerOptions& options) {
  if (std::string error; !options.IsValid(&error)) return Status::InvalidArgument(error);
  StatusOr<std::shared_ptr<grpc::ServerCredentials>> credentials =
      MakeServerCredentials(options.tls);
  if (!credentials.ok()) return credentials.status();
  // A busy port is one clear line, before gRPC's own log lines about it.
  if (Status s = CheckCanListen(options.listen, "listen (--listen)", "--listen"); !s.ok()) return s;
  std::unique_ptr<PalletdockServer> server(new PalletdockServer(options));
  if (!options.metrics.empty()) {
    HttpEndpointOptions http_options;
    for (size_t at = 0; at <= options.metrics_hosts.size();) {
      const size_t comma =
          std::min(options.metrics_hosts.find(',', at), options.metrics_hosts.size());
      if (comma > at)
        http_options.allowed_hosts.push_back(options.metrics_hosts.substr(at, comma - at));
      at = comma + 1;
    }
    StatusOr<std::unique_ptr<HttpEndpoint>> http =
        HttpEndpoint::Start(options.metrics, http_options);
    if (!http.ok()) return http.status();
    server->http_ = std::move(http).value();
    server->http_->AddPage("/metrics",
                           MetricsPage({server->metrics_.registry(), server->process_metrics_}));
    server->metrics_port_ = server->http_->port();
    if (options.fleet_page) {
      server->fleet_page_ = std::make_unique<FleetPage>(
          &server->sessions_, &server->pool_, server->metrics_.registry(), PROJECT_VERSION);
      server->fleet_page_->AddTo(server->http_.get());
    }
  }
  // OpenCV runs its image functions (colour conversion, morphology of the
  // vision filter) on a TBB pool as wide as the machine: one request with an
  // image would then take every core from the other trucks. Each request
  // runs on the one thread the work pool gives it (see WorkPool).
  cv::setNumThreads(0);
  DistanceFieldCache::Shared().SetCapacity(
      static_cast<size_t>(options.limits.distance_field_cache_bytes));

  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort(options.listen, *credentials, &port);
  SetConnectionArguments(options.connections, &builder);
  // gRPC sets SO_REUSEPORT by default: a second server on a busy port would
  // start and take half of its calls.
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  builder.RegisterService(&server->service_);
  builder.RegisterService(&server->health_);
  builder.SetMaxReceiveMessageSize(options.limits.max_message_bytes + kReceiveSlackBytes);
  // Only the health service is synchronous (a gRPC thread per call): its
  // threads are bounded all the same, so that no client can make thousands
  // (beyond it gRPC answers RESOURCE_EXHAUSTED). The Palletdock RPCs hold no
  // thread of their own (the event loop's are fixed).
  grpc::ResourceQuota quota("palletdockd");
  quota.SetMaxThreads(MaxGrpcThreads(options));
  builder.SetResourceQuota(quota);
  // The event loop's completion queue (see EventLoop).
  std::unique_ptr<grpc::ServerCompletionQueue> queue = builder.AddCompletionQueue();
  server->server_ = builder.BuildAndStart();
  if (server->server_) {  // even without a port: Shutdown() then stops the loop
    server->pool_.Start();
    server->loop_.Start(std::move(queue));
    server->service_.Start(server->loop_.queue());
  } else {  // nothing was built on the queue
    queue->Shutdown();
    void* tag = nullptr;
    bool ok = false;
    while (queue->Next(&tag, &ok)) {
    }
  }
  if (!server->server_ || port == 0)
    return Status::FailedPrecondition(
        "listen (--listen): cannot listen on " + options.listen +
        " (the address is in use, or not this machine's)" +
        (options.tls.enabled() ? " (or tls.cert_file and tls.key_file are not a certificate and "
                                 "its key)"
                               : ""));
  server->address_ = HostOf(options.listen) + ":" + std::to_string(port);
  server->fd_watch_ = std::make_unique<FdLimitWatch>();
  server->health_.SetServing(true);
  LogEvent("start",
           {{"listen", server->address_},
            {"metrics", options.metrics.empty() ? std::string("off")
                                                : HostOf(options.metrics) + ":" +
                                                      std::to_string(server->metrics_port_)},
            {"fleet_page", options.fleet_page && !options.metrics.empty() ? "on" : "off"},
            {"workers", std::to_string(server->pool_.threads())},
            {"queue_capacity", std::to_string(server->pool_.capacity())},
            {"expensive_threads", std::to_string(server->pool_.expensive_lane().threads)},
            {"tls", !options.tls.enabled() ? "off"
                    : options.tls.mutual() ? "mutual"
                                           : "on"},
            {"version", PROJECT_VERSION}});
  return server;
}

void PalletdockServer::Shutdown(double drain_seconds) {
  if (shut_down_) return;
  shut_down_ = true;
  health_.SetServing(false);
  LogEvent("draining", {{"seconds", std::to_string(drain_seconds)},
                        {"dock_streams", std::to_string(sessions_.size())}});
  // The service refuses new calls and waits for those in flight itself:
  // grpc::Server::Shutdown(deadline) alone can wait out the whole deadline
  // after a call the client cancelled.
  const bool drained = service_.Drain(drain_seconds);
  LogEvent("drained", {{"complete", drained ? "yes" : "no, cancelling the rest"}});
  // No call is asked for from here on; those asked for end with the server.
  service_.StopReceiving();
  // The Dock sessions' localizations stop (the streams end with the server).
  sessions_.EndAll();
  health_.Shutdown();
  server_->Shutdown(std::chrono::system_clock::now() + kShutdownGrace);
  server_->Wait();
  // The work still running sees its call cancelled and ends, answering it;
  // the loop takes those calls' last events (gRPC requires the queue to be
  // shut down after the server and after the last operation on it), then
  // stops. The service they report to is destroyed after this.
  pool_.Stop();
  if (!service_.WaitCallsGone(kLastEventsSeconds))
    LogEvent("stop_warning", {{"what", "calls still alive after the server stopped"}});
  loop_.Stop();
  LogEvent("stopped", {});
}

PalletdockServer::~PalletdockServer() {
  if (server_) Shutdown(0.0);
}

}  // namespace palletdock::server
