#ifndef PALLETDOCK_SERVER_MALFORMED_REQUEST_H_
#define PALLETDOCK_SERVER_MALFORMED_REQUEST_H_

#include <grpcpp/grpcpp.h>

#include <string>

#include "server/metrics_sink.h"

namespace palletdock::server {

// The answer to a call whose request bytes are not its message:
// INVALID_ARGUMENT naming the message type (gRPC itself answers INTERNAL
// "Unable to parse request", which reads as a server bug), counted in
// palletdock_malformed_requests_total{rpc}. The caller counts the call in
// palletdock_requests_total and logs it as any other. Every method is asked
// for raw and parsed by its handler (RpcHandler::OnMessage), so gRPC never
// parses, and never answers, a request itself.
grpc::Status MalformedRequest(const std::string& rpc, const std::string& message_type,
                              MetricsSink* metrics);

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_MALFORMED_REQUEST_H_
