#ifndef PALLETDOCK_SERVER_UNARY_CALL_REACTOR_H_
#define PALLETDOCK_SERVER_UNARY_CALL_REACTOR_H_

#include <grpcpp/grpcpp.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>

#include "server/log.h"

namespace palletdock::server {

// The reactor of a unary call answered later, from a pool worker (gRPC's
// callback API): no gRPC thread waits while the work runs, and the client's
// cancel (or its deadline passing) arrives as OnCancel, which raises the
// flag the work polls, instead of being looked for by a waiting thread.
// Finish must be called exactly once, also after a cancel; the reactor
// deletes itself when gRPC is done with the call.
class UnaryCallReactor final : public grpc::ServerUnaryReactor {
 public:
  UnaryCallReactor() : cancelled_(std::make_shared<std::atomic<bool>>(false)) {}

  // Raised once the client cancelled or the deadline passed. Shared so the
  // work may keep it beyond the reactor's life.
  std::shared_ptr<const std::atomic<bool>> cancelled() const { return cancelled_; }

  void OnCancel() override { cancelled_->store(true); }
  void OnDone() override { delete this; }

 private:
  std::shared_ptr<std::atomic<bool>> cancelled_;
};

// Receives a unary call's answer once it is known: its status and what the
// call's log line should say (outcome, model, ...). Handlers call it from
// whichever thread the answer is known on; the service finishes the call.
using UnaryDone = std::function<void(const grpc::Status& status, LogFields log)>;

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

#endif  // PALLETDOCK_SERVER_UNARY_CALL_REACTOR_H_
