#include "server/grpc_status.h"

#include "server/log.h"

namespace palletdock::server {

grpc::Status SafeStatus(const grpc::Status& status) {
  if (status.ok()) return status;
  return grpc::Status(status.error_code(),
                      CappedText(status.error_message(), kMaxErrorMessageBytes));
}

grpc::Status ToGrpcStatus(const Status& status) {
  return SafeStatus([&status] {
    switch (status.code()) {
      case StatusCode::kOk:
        return grpc::Status::OK;
      case StatusCode::kInvalidArgument:
        return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, status.message());
      case StatusCode::kNotFound:
        return grpc::Status(grpc::StatusCode::NOT_FOUND, status.message());
      case StatusCode::kFailedPrecondition:
        return grpc::Status(grpc::StatusCode::FAILED_PRECONDITION, status.message());
      case StatusCode::kCancelled:
        return grpc::Status(grpc::StatusCode::CANCELLED, status.message());
      case StatusCode::kInternal:
        break;
    }
    return grpc::Status(grpc::StatusCode::INTERNAL, status.message());
  }());
}

std::string GrpcCodeName(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::OK:
      return "OK";
    case grpc::StatusCode::CANCELLED:
      return "CANCELLED";
    case grpc::StatusCode::UNKNOWN:
      return "UNKNOWN";
    case grpc::StatusCode::INVALID_ARGUMENT:
      return "INVALID_ARGUMENT";
    case grpc::StatusCode::DEADLINE_EXCEEDED:
      return "DEADLINE_EXCEEDED";
    case grpc::StatusCode::NOT_FOUND:
      return "NOT_FOUND";
    case grpc::StatusCode::ALREADY_EXISTS:
      return "ALREADY_EXISTS";
    case grpc::StatusCode::PERMISSION_DENIED:
      return "PERMISSION_DENIED";
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
      return "RESOURCE_EXHAUSTED";
    case grpc::StatusCode::FAILED_PRECONDITION:
      return "FAILED_PRECONDITION";
    case grpc::StatusCode::ABORTED:
      return "ABORTED";
    case grpc::StatusCode::OUT_OF_RANGE:
      return "OUT_OF_RANGE";
    case grpc::StatusCode::UNIMPLEMENTED:
      return "UNIMPLEMENTED";
    case grpc::StatusCode::INTERNAL:
      return "INTERNAL";
    case grpc::StatusCode::UNAVAILABLE:
      return "UNAVAILABLE";
    case grpc::StatusCode::DATA_LOSS:
      return "DATA_LOSS";
    case grpc::StatusCode::UNAUTHENTICATED:
      return "UNAUTHENTICATED";
    default:
      return "UNKNOWN";
  }
}

}  // namespace palletdock::server
