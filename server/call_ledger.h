#ifndef PALLETDOCK_SERVER_CALL_LEDGER_H_
#define PALLETDOCK_SERVER_CALL_LEDGER_H_

#include <grpcpp/grpcpp.h>

#include <condition_variable>
#include <mutex>
#include <string>

#include "server/log.h"
#include "server/metrics_sink.h"
#include "server/rate_limiter.h"
#include "server/server_options.h"

namespace palletdock::server {

// What the service keeps of every call, whatever its RPC: the calls in
// flight (for the drain), whether new calls are still asked for, the calls
// alive on the completion queue (for its shutdown), unary admission by
// truck certificate, and the count, latency and log line of each call's
// end. Thread-safe.
class CallLedger {
 public:
  // All must outlive the ledger.
  CallLedger(const ServerOptions* options, TruckLimits* truck_limits, MetricsSink* metrics);

  // Counts a call in flight for Drain; false (answer UNAVAILABLE) when draining.
  bool Enter();
  void Leave();
  // From now on Enter refuses; waits up to `seconds` for the calls in
  // flight to Leave. True when they all did.
  bool Drain(double seconds);

  // Whether calls are still asked for (false after StopReceiving: the
  // server is about to shut down, and an operation started on its queue
  // after that would abort the process).
  bool receiving() const;
  void StopReceiving();

  // A call object (asked for or in progress) was made or deleted.
  void CallMade();
  void CallGone();
  // Waits up to `seconds` until no call object is left. True when none is.
  bool WaitCallsGone(double seconds);

  // A unary call from a truck certificate (mutual TLS) takes a token of the
  // truck's request bucket: RESOURCE_EXHAUSTED when there is none. Adds the
  // truck to the log line.
  grpc::Status AdmitUnary(const std::string& rpc, const grpc::ServerContextBase& context,
                          LogFields* log) const;

  // Counts, times and logs a finished call (palletdock_requests_total by
  // rpc and code, palletdock_request_duration_seconds but for Dock).
  void Record(const std::string& rpc, const std::string& peer, double seconds,
              const grpc::Status& status, LogFields fields) const;

 private:
  const ServerOptions* options_;
  TruckLimits* truck_limits_;
  MetricsSink* metrics_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  bool draining_ = false;
  bool receiving_ = true;
  int in_flight_ = 0;
  int alive_ = 0;
};

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_CALL_LEDGER_H_
