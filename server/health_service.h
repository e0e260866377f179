#ifndef PALLETDOCK_SERVER_HEALTH_SERVICE_H_
#define PALLETDOCK_SERVER_HEALTH_SERVICE_H_

#include <grpcpp/grpcpp.h>

#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>

#include "grpc/health/v1/health.grpc.pb.h"

namespace palletdock::server {

// grpc.health.v1 for palletdockd: the server as a whole ("") and
// palletdock.v1.Palletdock are SERVING from Start until draining begins,
// NOT_SERVING after. Load balancers, Kubernetes' gRPC probes and
// palletdock-health-probe ask Check; Watch streams every change.
//
// Why not gRPC's default health service: it uses the callback API, which
// would start gRPC's own callback threads beside the event loop (see
// docs/design.md, "How calls are served"). This one uses the synchronous
// API: its threads are gRPC's synchronous ones, so health answers even
// while the event loop and every worker are busy.
class HealthService final : public grpc::health::v1::Health::Service {
 public:
  // Every known service's status; Watch streams send the change.
  void SetServing(bool serving);

  // Ends the Watch streams (the server is about to shut down; they would
  // otherwise hold it until they are cancelled).
  void Shutdown();

  grpc::Status Check(grpc::ServerContext* context,
                     const grpc::health::v1::HealthCheckRequest* request,
                     grpc::health::v1::HealthCheckResponse* response) override;

  grpc::Status Watch(grpc::ServerContext* context,
                     const grpc::health::v1::HealthCheckRequest* request,
                     grpc::ServerWriter<grpc::health::v1::HealthCheckResponse>* writer) override;

 private:
  // The status of `service`; SERVICE_UNKNOWN for one the server has not.
  grpc::health::v1::HealthCheckResponse::ServingStatus StatusOf(const std::string& service) const;

  mutable std::mutex mutex_;
  std::condition_variable changed_;
  bool serving_ = false;
  bool shut_down_ = false;
};

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_HEALTH_SERVICE_H_
