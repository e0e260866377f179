#include "server/health_service.h"

#include <chrono>

namespace palletdock::server {
namespace {

using grpc::health::v1::HealthCheckResponse;

// A synchronous stream hears of its cancel only by asking.
constexpr std::chrono::milliseconds kCancelLookInterval{100};

bool IsKnownService(const std::string& service) {
  return service.empty() || service == "palletdock.v1.Palletdock";
}

}  // namespace

void HealthService::SetServing(bool serving) {
  std::lock_guard<std::mutex> lock(mutex_);
  serving_ = serving;
  changed_.notify_all();
}

void HealthService::Shutdown() {
  std::lock_guard<std::mutex> lock(mutex_);
  shut_down_ = true;
  changed_.notify_all();
}

HealthCheckResponse::ServingStatus HealthService::StatusOf(const std::string& service) const {
  if (!IsKnownService(service)) return HealthCheckResponse::SERVICE_UNKNOWN;
  return serving_ ? HealthCheckResponse::SERVING : HealthCheckResponse::NOT_SERVING;
}

grpc::Status HealthService::Check(grpc::ServerContext* /*context*/,
                                  const grpc::health::v1::HealthCheckRequest* request,
                                  HealthCheckResponse* response) {
  if (!IsKnownService(request->service()))
    return grpc::Status(grpc::StatusCode::NOT_FOUND,
                        "service: no service '" + request->service() +
                            "' here (known: '' for the server, palletdock.v1.Palletdock)");
  std::lock_guard<std::mutex> lock(mutex_);
  response->set_status(StatusOf(request->service()));
  return grpc::Status::OK;
}

grpc::Status HealthService::Watch(grpc::ServerContext* context,
                                  const grpc::health::v1::HealthCheckRequest* request,
                                  grpc::ServerWriter<HealthCheckResponse>* writer) {
  std::unique_lock<std::mutex> lock(mutex_);
  // Sent first whatever it is, then at every change (an unknown service is
  // not an error for Watch: it may appear later, says the protocol).
  bool first = true;
  HealthCheckResponse::ServingStatus sent = HealthCheckResponse::UNKNOWN;
  while (!shut_down_) {
    const HealthCheckResponse::ServingStatus now = StatusOf(request->service());
    if (first || now != sent) {
      HealthCheckResponse response;
      response.set_status(now);
      lock.unlock();
      const bool written = writer->Write(response);
      lock.lock();
      if (!written) return grpc::Status(grpc::StatusCode::CANCELLED, "the watcher left");
      first = false;
      sent = now;
    }
    changed_.wait_for(lock, kCancelLookInterval);
    if (context->IsCancelled()) return grpc::Status(grpc::StatusCode::CANCELLED, "cancelled");
  }
  return grpc::Status(grpc::StatusCode::UNAVAILABLE, "server is shutting down");
}

}  // namespace palletdock::server
