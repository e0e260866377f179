#ifndef PALLETDOCK_SERVER_GRPC_STATUS_H_
#define PALLETDOCK_SERVER_GRPC_STATUS_H_

#include <grpcpp/grpcpp.h>

#include <string>

#include "core/common/status.h"

namespace palletdock::server {

// Core's codes at the server edge: bad input INVALID_ARGUMENT, an unknown
// model NOT_FOUND, an infeasible plan FAILED_PRECONDITION, a bug INTERNAL.
// Messages are capped and sanitised as SafeStatus does.
grpc::Status ToGrpcStatus(const Status& status);

// `status` with its message made safe to send: control characters replaced
// and cut to kMaxErrorMessageBytes (log.h). An error echoing an 8 KB client
// name would otherwise exceed the client's metadata limit, which the client
// reports as RESOURCE_EXHAUSTED, read as "busy, retry later".
grpc::Status SafeStatus(const grpc::Status& status);

// "INVALID_ARGUMENT", "OK", ...: the code label of metrics and logs.
std::string GrpcCodeName(grpc::StatusCode code);

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_GRPC_STATUS_H_
