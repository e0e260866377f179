#ifndef PALLETDOCK_SERVER_POOL_CALL_H_
#define PALLETDOCK_SERVER_POOL_CALL_H_

#include <grpcpp/grpcpp.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "server/work_pool.h"

namespace palletdock::server {

// The RESOURCE_EXHAUSTED answer of a call the pool refused.
inline grpc::Status PoolBusyStatus(const WorkPool& pool, bool expensive) {
  return grpc::Status(
      grpc::StatusCode::RESOURCE_EXHAUSTED,
      expensive ? "server busy: the expensive lane's queue is full (" +
                      std::to_string(pool.expensive_lane().capacity) +
                      " expensive calls waiting, see expensive_lane in docs/operations.md); retry "
                      "later"
                : "server busy: the work queue is full (" + std::to_string(pool.capacity()) +
                      " waiting); retry later");
}

// What became of a unary call's work on the pool. `status` is OK when a
// worker took the work (its answer in `result`, none if the call was
// cancelled before it started) and RESOURCE_EXHAUSTED when the queue was
// full. `cancelled` is set when the call was cancelled, or its deadline
// passed, by the time the work ended: nobody waits for the answer then.
template <typename T>
struct PoolOutcome {
  grpc::Status status;
  bool cancelled = false;
  std::optional<T> result;
  double queue_seconds = 0.0;  // time the work waited for a worker
};

// Runs `work` on the pool for a unary call and hands the outcome to `then`,
// exactly once: on the worker when the work ends, or at once on the calling
// thread when the queue is full (nobody's call waits in a queue that cannot
// take it). Work whose call was cancelled before a worker took it never
// runs, so no core goes to an answer nobody waits for; running work sees the
// cancel through the `abandoned` check it is given (the localizer polls it
// between generations and stops): `cancelled` is the flag the event loop
// raises when the call's done event says so (RpcCall::cancelled).
// `work_class` says whose turn the work waits in and whether it goes to the
// expensive lane (WorkPool::TrySubmit).
template <typename T>
void RunOnPoolThen(WorkPool* pool, std::shared_ptr<const std::atomic<bool>> cancelled,
                   std::function<T(const std::function<bool()>& abandoned)> work,
                   std::function<void(PoolOutcome<T>)> then, const WorkClass& work_class = {}) {
  const auto queued = std::chrono::steady_clock::now();
  // The task owns `then` until it runs; a refused submission leaves it here.
  auto shared_then = std::make_shared<std::function<void(PoolOutcome<T>)>>(std::move(then));
  const bool accepted = pool->TrySubmit(
      [cancelled, work = std::move(work), shared_then, queued] {
        PoolOutcome<T> outcome;
        outcome.queue_seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - queued).count();
        const std::function<bool()> abandoned = [&cancelled] { return cancelled->load(); };
        if (!abandoned()) outcome.result = work(abandoned);
        outcome.cancelled = abandoned();
        (*shared_then)(std::move(outcome));
      },
      work_class);
  if (accepted) return;
  PoolOutcome<T> refused;
  refused.status = PoolBusyStatus(*pool, work_class.expensive);
  (*shared_then)(std::move(refused));
}

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_POOL_CALL_H_
