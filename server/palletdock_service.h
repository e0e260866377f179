#ifndef PALLETDOCK_SERVER_PALLETDOCK_SERVICE_H_
#define PALLETDOCK_SERVER_PALLETDOCK_SERVICE_H_

#include <grpcpp/grpcpp.h>
#include <grpcpp/support/sync_stream.h>

#include <atomic>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include "palletdock/v1/palletdock_service.grpc.pb.h"
#include "server/async_unary_call.h"
#include "server/dock_handler.h"
#include "server/localize_handler.h"
#include "server/metrics_sink.h"
#include "server/plan_path_handler.h"
#include "server/rate_limiter.h"
#include "server/server_options.h"
#include "server/session_registry.h"
#include "server/unary_done.h"
#include "server/work_pool.h"

namespace palletdock::server {

// palletdock.v1.Palletdock: each RPC goes to its handler; this class only
// does what every call shares (the request counter and latency histogram by
// rpc and code, and the call's log line).
//
// Localize, the call a fleet makes most, uses gRPC's async API: the work
// pool keeps the next call asked for on its queue (RequestCalls)
// and an idle worker that takes a call runs it itself (see WorkPool).
// PlanPath and Dock use the synchronous API. PlanPath is rare and takes a
// millisecond: its gRPC thread hands the work to the pool and waits. A Dock
// stream is a control loop that holds its thread for the whole docking
// anyway. No method uses the callback API: its threads would be gRPC
// pollers too, and take the reading of Localize calls from the workers (see
// WorkPool); the synchronous API's queues are not
// polled in a server that also has async queues.
class PalletdockService final
    : public v1::Palletdock::WithRawMethod_Localize<v1::Palletdock::Service> {
 public:
  // All must outlive the service.
  PalletdockService(const ServerOptions* options, WorkPool* pool, SessionRegistry* sessions,
                    TruckLimits* truck_limits, MetricsSink* metrics);

  // Asks gRPC for the next Localize call on `queue`, the work pool's one
  // queue, unless asked for already. Any thread.
  void RequestCalls(grpc::ServerCompletionQueue* queue);

  grpc::Status PlanPath(grpc::ServerContext* context, const v1::PlanPathCall* call,
                        v1::PlanPathReply* reply) override;

  // Dock, registered raw (see ParsingDockStream) in the constructor.
  grpc::Status ServeDock(grpc::ServerContext* context, ParsingDockStream::Raw* raw);

  // From now on new calls get UNAVAILABLE; waits up to `seconds` for the
  // calls and streams in flight to end. True when they all did.
  bool Drain(double seconds);

 private:
  // Counts a call in flight for Drain; false (answer UNAVAILABLE) when draining.
  bool Enter();
  void Leave();

  // A unary call from a truck certificate (mutual TLS) takes a token of the
  // truck's request bucket: RESOURCE_EXHAUSTED when there is none. Adds the
  // truck to the log line.
  grpc::Status AdmitUnary(const std::string& rpc, const grpc::ServerContextBase& context,
                          LogFields* log);

  using LocalizeCall = AsyncUnaryCall<v1::LocalizeCall, v1::LocalizeReply>;

  // A request of more bytes than this is parsed and checked on the work
  // pool's expensive lane (8 MB of beams take milliseconds that a worker
  // owes other trucks); typical calls are tens of KB.
  static constexpr size_t kLargeRequestBytes = 1 << 20;

  // A Localize call arrived: parsed here, or on the expensive lane when large.
  void ServeLocalize(LocalizeCall* call);
  // A parsed one.
  void ServeParsedLocalize(LocalizeCall* call);

  // The steps every unary call shares: Enter, admission, then `start` (the
  // handler), whose answer is counted, logged and handed to `finish`.
  // `on_ok` runs first on a successful answer (the total time is filled in).
  void RunUnary(
      const std::string& rpc, grpc::ServerContextBase* context,
      std::shared_ptr<const std::atomic<bool>> cancelled,
      const std::function<void(std::shared_ptr<const std::atomic<bool>>, UnaryDone)>& start,
      std::function<void(double seconds)> on_ok, std::function<void(const grpc::Status&)> finish);

  // Counts, times and logs a finished call.
  void Finish(const std::string& rpc, const std::string& peer, double seconds,
              const grpc::Status& status, LogFields fields) const;

  const ServerOptions* options_;
  WorkPool* pool_;
  TruckLimits* truck_limits_;
  MetricsSink* metrics_;
  std::mutex mutex_;
  std::condition_variable idle_;
  bool draining_ = false;
  int in_flight_ = 0;
  std::atomic<bool> localize_asked_{false};  // a Localize call is asked for
  // Bound once: a call keeps a pointer to serve_localize_.
  const LocalizeCall::RequestFn request_localize_;
  const LocalizeCall::ServeFn serve_localize_;
  LocalizeHandler localize_;
  PlanPathHandler plan_path_;
  DockHandler dock_;
};

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_PALLETDOCK_SERVICE_H_
