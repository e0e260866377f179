#include "server/call_ledger.h"

#include <chrono>
#include <utility>

#include "server/grpc_status.h"
#include "server/tls_identity.h"

namespace palletdock::server {

CallLedger::CallLedger(const ServerOptions* options, TruckLimits* truck_limits,
                       MetricsSink* metrics)
    : options_(options), truck_limits_(truck_limits), metrics_(metrics) {}

bool CallLedger::Enter() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (draining_) return false;
  ++in_flight_;
  return true;
}

void CallLedger::Leave() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (--in_flight_ == 0) changed_.notify_all();
}

bool CallLedger::Drain(double seconds) {
  std::unique_lock<std::mutex> lock(mutex_);
  draining_ = true;
  return changed_.wait_for(lock, std::chrono::duration<double>(seconds),
                           [this] { return in_flight_ == 0; });
}

bool CallLedger::receiving() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return receiving_;
}

void CallLedger::StopReceiving() {
  std::lock_guard<std::mutex> lock(mutex_);
  receiving_ = false;
}

void CallLedger::CallMade() {
  std::lock_guard<std::mutex> lock(mutex_);
  ++alive_;
}

void CallLedger::CallGone() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (--alive_ == 0) changed_.notify_all();
}

bool CallLedger::WaitCallsGone(double seconds) {
  std::unique_lock<std::mutex> lock(mutex_);
  return changed_.wait_for(lock, std::chrono::duration<double>(seconds),
                           [this] { return alive_ == 0; });
}

grpc::Status CallLedger::AdmitUnary(const std::string& rpc, const grpc::ServerContextBase& context,
                                    LogFields* log) const {
  // Unary calls name no truck in their messages: only a truck certificate
  // says whose budget they take. Callers without one are bounded by the
  // work queue alone.
  if (!options_->tls.mutual()) return grpc::Status::OK;
  const PeerIdentity peer = IdentityOf(context);
  if (peer.truck_id.empty()) return grpc::Status::OK;
  log->emplace_back("truck", peer.truck_id);
  if (truck_limits_->requests.Admit(peer.truck_id)) return grpc::Status::OK;
  metrics_->Increment("palletdock_rate_limited_total", {{"rpc", rpc}, {"limit", "requests"}});
  return grpc::Status(
      grpc::StatusCode::RESOURCE_EXHAUSTED,
      RateLimitMessage(peer.truck_id, "rate_limits.requests", truck_limits_->requests.limit()));
}

void CallLedger::Record(const std::string& rpc, const std::string& peer, double seconds,
                        const grpc::Status& status, LogFields fields) const {
  const std::string code = GrpcCodeName(status.error_code());
  metrics_->Increment("palletdock_requests_total", {{"rpc", rpc}, {"code", code}});
  if (rpc != "Dock")
    metrics_->Observe("palletdock_request_duration_seconds", {{"rpc", rpc}}, seconds);
  LogFields line = {{"rpc", rpc}, {"peer", peer}, {"code", code}, {"ms", Millis(seconds)}};
  for (auto& field : fields) line.push_back(std::move(field));
  if (!status.ok()) line.emplace_back("error", status.error_message());
  LogEvent("rpc", line);
}

}  // namespace palletdock::server
