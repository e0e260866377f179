#ifndef PALLETDOCK_SERVER_WORK_POOL_H_
#define PALLETDOCK_SERVER_WORK_POOL_H_

#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "server/fair_queue.h"
#include "server/metrics_sink.h"

namespace palletdock::server {

// Who a work pool task is for and what it costs (see WorkPool).
struct WorkClass {
  std::string client;  // round-robin key: a connection, a truck
  bool expensive = false;
};

// The work pool's expensive lane: `threads` >= 1 run expensive tasks,
// `capacity` >= 0 more may wait for them (beyond that they are refused like
// a full queue).
struct ExpensiveLane {
  int threads = 1;
  int capacity = 2;
};

// A fixed set of worker threads behind a bounded queue: the heavy work
// (localizations, plans) runs here, so its concurrency is the number of
// cores however many calls arrive, and a full queue refuses new work at once
// instead of letting it pile up behind work that will miss its deadline.
//
// The workers know nothing of gRPC: the server's event loop (EventLoop)
// takes every call's events and hands work here with TrySubmit; a worker
// only runs tasks. A call's cancel reaches running work as the flag the
// event loop raises (see RpcCall::cancelled), which the localizer polls
// between generations; nothing here looks at a completion queue.
//
// Isolation (one client's costly calls must not slow every other truck):
// - Waiting tasks are taken round robin per client (FairQueue), so a burst
//   from one client delays another client's call by one task, not by all.
// - Expensive work (WorkClass::expensive: large scan sets, Monte Carlo
//   covariance, a large client model's first distance field, a large image)
//   never runs on a worker. It goes to the expensive lane: its own threads
//   behind a small queue of its own, at a lower CPU priority than the
//   workers. However many expensive calls arrive, every worker stays free
//   for the cheap calls, and where a cheap call and expensive work share a
//   core the cheap call gets it first. The lane's threads are the only cap
//   expensive work needs: each task runs on one thread (the localizer and
//   Eigen start none of their own, and the server turns OpenCV's pool off,
//   see PalletdockServer::Start).
class WorkPool {
 public:
  // `threads` >= 1, `capacity` >= 0 waiting tasks. Queue depth, busy workers
  // and rejections (palletdock_work_queue_depth, palletdock_work_busy_workers,
  // palletdock_work_rejected_total; the lane's in
  // palletdock_work_expensive_queue_depth, palletdock_work_expensive_busy)
  // go to `metrics`; it must outlive the pool. No thread runs before Start.
  WorkPool(int threads, int capacity, MetricsSink* metrics, ExpensiveLane lane = {});
  // Stop()s.
  ~WorkPool();

  WorkPool(const WorkPool&) = delete;
  WorkPool& operator=(const WorkPool&) = delete;

  // Starts the workers and the expensive lane's threads.
  void Start();

  // Refuses new tasks, lets the queued and running ones end, then joins the
  // threads. Afterwards no task runs: what they reference may be destroyed.
  // Idempotent.
  void Stop();

  // A cheap task is queued in `work`'s client's turn and wakes an idle
  // worker; false (and the task is dropped) when `capacity` tasks already
  // wait. An expensive task goes to the expensive lane's queue, false when
  // that is full; from a lane thread (the task it runs asking for more
  // expensive work, e.g. a large call parsed there) it runs at once. Tasks
  // must not throw.
  bool TrySubmit(std::function<void()> task, const WorkClass& work = {});

  int threads() const { return thread_count_; }
  int capacity() const { return capacity_; }
  const ExpensiveLane& expensive_lane() const { return lane_; }

 private:
  // Added to the process's nice value for the worker threads (Linux
  // per-thread priority; see RunWorker()).
  static constexpr int kWorkerNiceness = 5;
  // And for the expensive lane's threads: a worker's weight is about 10x
  // theirs in Linux's scheduler (nice 5 against 15), so a cheap call that
  // shares a core with expensive work gets ~90 % of it.
  static constexpr int kExpensiveNiceness = 15;

  // Runs the tasks of `queue` (the workers' or the lane's) until Stop() ends
  // it, at `niceness` above the process.
  void Run(FairQueue* queue, std::condition_variable* ready, int niceness, const char* depth_gauge,
           const char* busy_gauge);

  // Whether the calling thread is an expensive lane thread.
  static thread_local bool on_expensive_lane_;

  const int thread_count_;
  const int capacity_;
  MetricsSink* const metrics_;
  const ExpensiveLane lane_;
  std::vector<std::thread> threads_;

  std::mutex mutex_;
  std::condition_variable task_ready_;       // a cheap task, or the end
  std::condition_variable expensive_ready_;  // an expensive task, or the end
  FairQueue tasks_;
  FairQueue expensive_tasks_;
  bool started_ = false;
  bool stopping_ = false;  // Stop() ran: no new tasks; threads end when their queue is empty
};

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_WORK_POOL_H_
