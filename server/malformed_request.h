#ifndef PALLETDOCK_SERVER_MALFORMED_REQUEST_H_
#define PALLETDOCK_SERVER_MALFORMED_REQUEST_H_

#include <grpcpp/grpcpp.h>
#include <grpcpp/support/server_interceptor.h>

#include <string>

#include "server/metrics_sink.h"

namespace palletdock::server {

// The answer to a call whose request bytes are not its message:
// INVALID_ARGUMENT naming the message type (gRPC itself answers INTERNAL
// "Unable to parse request", which reads as a server bug), counted in
// palletdock_malformed_requests_total{rpc}. The caller counts the call in
// palletdock_requests_total and logs it as any other.
grpc::Status MalformedRequest(const std::string& rpc, const std::string& message_type,
                              MetricsSink* metrics);

// For the synchronous methods (PlanPath), whose parse failures gRPC answers
// before the service's handler runs: the interceptor turns that answer into
// MalformedRequest's and counts (palletdock_requests_total{rpc, code}) and
// logs the call, which the service never saw. Localize is asked for raw and
// parses its requests itself (AsyncUnaryCall).
class MalformedRequestInterceptorFactory
    : public grpc::experimental::ServerInterceptorFactoryInterface {
 public:
  // `metrics` must outlive the server.
  explicit MalformedRequestInterceptorFactory(MetricsSink* metrics) : metrics_(metrics) {}

  grpc::experimental::Interceptor* CreateServerInterceptor(
      grpc::experimental::ServerRpcInfo* info) override;

 private:
  MetricsSink* metrics_;
};

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_MALFORMED_REQUEST_H_
