#ifndef PALLETDOCK_SERVER_CANCELLATION_STATUS_H_
#define PALLETDOCK_SERVER_CANCELLATION_STATUS_H_

#include <grpcpp/grpcpp.h>

#include <chrono>

namespace palletdock::server {

// What a cancelled call is counted as: DEADLINE_EXCEEDED when its deadline
// has passed (gRPC cancels on its own clock reading, so within a few ms of
// the deadline is the deadline's), CANCELLED otherwise. The client sees
// gRPC's own status either way; this is for metrics and the log line.
inline grpc::Status CancellationStatus(std::chrono::system_clock::time_point deadline) {
  constexpr auto kClockSlack = std::chrono::milliseconds(5);
  if (std::chrono::system_clock::now() + kClockSlack >= deadline)
    return grpc::Status(grpc::StatusCode::DEADLINE_EXCEEDED,
                        "deadline exceeded before the work finished");
  return grpc::Status(grpc::StatusCode::CANCELLED, "cancelled by the client");
}

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_CANCELLATION_STATUS_H_
