#ifndef PALLETDOCK_SERVER_WORK_POOL_H_
#define PALLETDOCK_SERVER_WORK_POOL_H_

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "core/common/metrics_sink.h"

namespace palletdock::server {

// A fixed set of worker threads behind a bounded queue. gRPC's own threads
// only receive and answer; the heavy work (localizations, plans) runs here,
// so its concurrency is the number of cores no matter how many calls arrive,
// and a full queue refuses new work at once instead of letting it pile up
// behind work that will miss its deadline anyway.
class WorkPool {
 public:
  // `threads` >= 1, `capacity` >= 0 waiting tasks. Queue depth and rejections
  // go to `metrics` (palletdock_work_queue_depth,
  // palletdock_work_rejected_total); it must outlive the pool.
  WorkPool(int threads, int capacity, MetricsSink* metrics);
  // Runs what is queued, then joins the threads.
  // Stop()s.
  ~WorkPool();

  // Refuses new tasks, runs the queued ones to their end and joins the
  // workers. Afterwards no task runs: what they reference may be destroyed.
  // Idempotent.
  void Stop();

  WorkPool(const WorkPool&) = delete;
  WorkPool& operator=(const WorkPool&) = delete;

  // Queues `task`; false (and the task is dropped) when `capacity` tasks
  // already wait. Tasks must not throw.
  bool TrySubmit(std::function<void()> task);

  int threads() const { return static_cast<int>(threads_.size()); }
  int capacity() const { return capacity_; }

 private:
  // Added to the process's nice value for the worker threads (Linux
  // per-thread priority; see Run()).
  static constexpr int kWorkerNiceness = 5;

  void Run();

  const int capacity_;
  MetricsSink* const metrics_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::function<void()>> queue_;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_WORK_POOL_H_
