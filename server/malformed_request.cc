#include "server/malformed_request.h"

namespace palletdock::server {

grpc::Status MalformedRequest(const std::string& rpc, const std::string& message_type,
                              MetricsSink* metrics) {
  metrics->Increment("palletdock_malformed_requests_total", {{"rpc", rpc}});
  return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                      "request: the bytes are not a valid " + message_type + " message");
}

}  // namespace palletdock::server
