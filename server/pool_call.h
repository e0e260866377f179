#ifndef PALLETDOCK_SERVER_POOL_CALL_H_
#define PALLETDOCK_SERVER_POOL_CALL_H_

#include <grpcpp/grpcpp.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>

#include "server/work_pool.h"

namespace palletdock::server {

// Runs `work` on the pool for a unary RPC and waits for it, or for the
// client to give up. A call the client cancelled, or whose deadline passed,
// returns at once with CANCELLED / DEADLINE_EXCEEDED; if its work has not
// started yet it never will (the worker skips it), so nobody's cores go to
// an answer nobody waits for. Work already running is told through the
// `abandoned` check it is given (the localizer polls it between generations
// and stops), and its answer is discarded. A full queue is
// RESOURCE_EXHAUSTED without waiting. `queue_seconds` receives the time the
// work waited for a worker.
template <typename T>
grpc::Status RunCancellableOnPool(WorkPool* pool, grpc::ServerContext* context,
                                  std::function<T(const std::function<bool()>& abandoned)> work,
                                  T* out, double* queue_seconds) {
  struct Shared {
    std::mutex mutex;
    std::condition_variable done_cv;
    bool done = false;
    std::atomic<bool> abandoned{false};
    std::optional<T> result;
    double queue_seconds = 0.0;
  };
  auto shared = std::make_shared<Shared>();
  const auto queued = std::chrono::steady_clock::now();
  const bool accepted = pool->TrySubmit([shared, work = std::move(work), queued] {
    const auto started = std::chrono::steady_clock::now();
    std::optional<T> result;
    const std::function<bool()> abandoned = [&shared] { return shared->abandoned.load(); };
    if (!shared->abandoned.load()) result = work(abandoned);
    std::lock_guard<std::mutex> lock(shared->mutex);
    shared->queue_seconds = std::chrono::duration<double>(started - queued).count();
    shared->result = std::move(result);
    shared->done = true;
    shared->done_cv.notify_all();
  });
  if (!accepted) {
    return grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                        "server busy: the work queue is full (" + std::to_string(pool->capacity()) +
                            " waiting); retry later");
  }
  // gRPC's sync API has no cancellation callback, so the wait wakes up
  // regularly to look; 2 ms is small beside any localization.
  constexpr auto kPoll = std::chrono::milliseconds(2);
  std::unique_lock<std::mutex> lock(shared->mutex);
  while (!shared->done) {
    // gRPC cancels a call whose deadline passed, on its own clock reading:
    // a cancellation at (or within a poll of) the deadline is the deadline's.
    const auto now = std::chrono::system_clock::now();
    if (now > context->deadline() || context->IsCancelled()) {
      shared->abandoned = true;
      if (now + kPoll >= context->deadline())
        return grpc::Status(grpc::StatusCode::DEADLINE_EXCEEDED,
                            "deadline exceeded before the work finished");
      return grpc::Status(grpc::StatusCode::CANCELLED, "cancelled by the client");
    }
    shared->done_cv.wait_for(lock, kPoll);
  }
  *queue_seconds = shared->queue_seconds;
  if (!shared->result) return grpc::Status(grpc::StatusCode::CANCELLED, "abandoned");
  *out = std::move(*shared->result);
  return grpc::Status::OK;
}

// RunCancellableOnPool for work that cannot stop part-way (it runs to its end).
template <typename T>
grpc::Status RunOnPool(WorkPool* pool, grpc::ServerContext* context, std::function<T()> work,
                       T* out, double* queue_seconds) {
  return RunCancellableOnPool<T>(
      pool, context, [work = std::move(work)](const std::function<bool()>&) { return work(); }, out,
      queue_seconds);
}

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_POOL_CALL_H_
