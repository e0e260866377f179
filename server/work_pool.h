#ifndef PALLETDOCK_SERVER_WORK_POOL_H_
#define PALLETDOCK_SERVER_WORK_POOL_H_

#include <grpcpp/grpcpp.h>

#include <chrono>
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
// The workers share one gRPC completion queue, on which the service always
// has the next Localize call asked for (RequestCalls, again after every
// arrival). An idle worker waits on that queue; the one that takes a call
// runs it there and then (TrySubmit from the call's arrival runs the work
// inline), so an idle server answers without a thread hand-off. Other work
// (PlanPath, Dock streams' localizations) is queued and wakes an idle
// worker.
//
// Why no other thread waits on the queue: every thread waiting on a
// completion queue is one of gRPC's pollers, and the pollers take turns
// reading every connection, so a thread that is not the worker to run a
// call would read it and hand it over (a thread switch each way). With the
// workers the only pollers, an idle worker reads its own next call.
// Measured on a 2-core VM against the previous design (a queue per worker,
// a receiver thread waiting on a queue of its own, the callback API's
// threads): about 10 % more Localize throughput at 2 callers, p99 latency
// 1.8-2.2x the in-process median instead of 2.1-2.7x, and 5 system calls
// per call instead of 11.
//
// While every worker is busy, a call that arrives waits on the queue until
// a worker looks at it: when it ends a task, and every kLookInterval of a
// long task (HandleEventsWhileBusy, from the localizers' cancel checks). It
// then goes to the bounded queue, or is refused when that is full. A call's
// later events (a cancel, its answer sent) are seen the same way, so a
// cancelled search stops within that interval.
//
// Isolation (one client's costly calls must not slow every other truck):
// - Waiting tasks are taken round robin per client (FairQueue), so a burst
//   from one client delays another client's call by one task, not by all.
// - Expensive work (WorkClass::expensive: large scan sets, Monte Carlo
//   covariance, a large client model's first distance field) never runs on
//   a worker. It goes to the expensive lane: its own threads (not pollers of
//   the completion queue) behind a small queue of its own, at a lower CPU
//   priority than the workers. However many expensive calls arrive, every
//   worker stays free for the cheap calls, and where a cheap call and
//   expensive work share a core the cheap call gets it first. The lane's
//   threads are the only cap expensive work needs: each task runs on one
//   thread (the localizer and Eigen start none of their own, and the server
//   turns OpenCV's pool off, see PalletdockServer::Start).
class WorkPool {
 public:
  // Asks gRPC for the next calls on `queue` unless asked for already. Runs
  // with the pool's lock held: it must not call back into the pool.
  using RequestCalls = std::function<void(grpc::ServerCompletionQueue* queue)>;

  // `threads` >= 1, `capacity` >= 0 waiting tasks. Queue depth, busy workers
  // and rejections go to `metrics` (palletdock_work_queue_depth,
  // palletdock_work_busy_workers, palletdock_work_rejected_total; the lane's
  // in palletdock_work_expensive_queue_depth, palletdock_work_expensive_busy)
  // go to `metrics`; it must outlive the pool. No thread runs before Start.
  WorkPool(int threads, int capacity, MetricsSink* metrics, ExpensiveLane lane = {});
  // Stop()s.
  ~WorkPool();

  WorkPool(const WorkPool&) = delete;
  WorkPool& operator=(const WorkPool&) = delete;

  // Starts the workers on `queue`, a completion queue from the server's
  // builder. `request_calls` must be safe to call from any thread.
  void Start(std::unique_ptr<grpc::ServerCompletionQueue> queue, RequestCalls request_calls);

  // No more calls are asked for: before the server shuts down.
  void StopReceiving();

  // Refuses new tasks, lets the queued and running ones end (the workers
  // keep handling the queue's events meanwhile, so a call's cancel reaches
  // its work), handles the events left, then shuts the completion queue
  // down and joins the threads (after the server's Shutdown and Wait).
  // Running work answers its call when it ends, an operation on the queue:
  // gRPC aborts the process ("assertion failed: grpc_cq_begin_op") on one
  // started after the queue's Shutdown, so that comes last. Afterwards no
  // task runs: what they reference may be destroyed. Idempotent.
  void Stop();

  // A cheap task: runs at once when called from a worker handling the
  // arrival of a call it took while idle; otherwise queues it in `work`'s
  // client's turn, false (and the task is dropped) when `capacity` tasks
  // already wait. An expensive task goes to the expensive lane's queue,
  // false when that is full; from a lane thread (the task it runs asking
  // for more expensive work, e.g. a large call parsed there) it runs at
  // once. Tasks must not throw.
  bool TrySubmit(std::function<void()> task, const WorkClass& work = {});

  // From work running on a worker: handles the events that reached the
  // completion queue meanwhile (a cancel raises its call's flag; a call that
  // arrived goes to the queue or is refused), at most once per kLookInterval
  // of the work. Anywhere else it does nothing. The localizers' cancel
  // checks call it between generations.
  static void HandleEventsWhileBusy();

  int threads() const { return thread_count_; }
  int capacity() const { return capacity_; }
  const ExpensiveLane& expensive_lane() const { return lane_; }

 private:
  struct Worker;
  class WakeEvent;

  // Added to the process's nice value for the worker threads (Linux
  // per-thread priority; see RunWorker()).
  static constexpr int kWorkerNiceness = 5;
  // And for the expensive lane's threads: a worker's weight is about 10x
  // theirs in Linux's scheduler (nice 5 against 15), so a cheap call that
  // shares a core with expensive work gets ~90 % of it.
  static constexpr int kExpensiveNiceness = 15;
  // How often a busy worker looks at the completion queue. Looking costs
  // little (measured: every 1 ms lost about 1 % of the throughput, every
  // 10 ms nothing measurable), and most localizations end before the first
  // look.
  static constexpr std::chrono::milliseconds kLookInterval{10};

  void RunWorker(Worker* worker);
  // An expensive lane thread: runs the lane's tasks until Stop() ends it.
  void RunExpensive();
  // Runs `task` on the calling thread, counted busy in `busy_gauge`.
  void RunTask(const std::function<void()>& task,
               const char* busy_gauge = "palletdock_work_busy_workers");
  // active_ up and down around work (mutex_ not held).
  void EnterActive();
  void LeaveActive();
  // The next call is asked for, unless StopReceiving ran (mutex_ held).
  void AskForCalls();
  // Handles an event taken from the queue, then asks for the next call.
  void Handle(void* tag, bool ok);
  // Handles every event already on the queue, without waiting for more
  // (arrivals go to the bounded queue or are refused).
  void TakeEventsWithoutWaiting(Worker* worker);
  // An alarm on the queue for an idle worker, if any, while tasks wait.
  void WakeIdleWorker();
  void WakeIdleWorkerLocked();  // mutex_ held

  // The worker the calling thread is, if any.
  static thread_local Worker* current_worker_;
  // Whether the calling thread is an expensive lane thread.
  static thread_local bool on_expensive_lane_;

  const int thread_count_;
  const int capacity_;
  MetricsSink* const metrics_;
  const ExpensiveLane lane_;
  RequestCalls request_calls_;
  std::unique_ptr<grpc::ServerCompletionQueue> queue_;
  std::vector<std::unique_ptr<Worker>> workers_;
  std::vector<std::thread> expensive_threads_;

  std::mutex mutex_;
  std::condition_variable quiet_;            // active_ fell to 0
  std::condition_variable expensive_ready_;  // an expensive task, or the lane's end
  FairQueue tasks_;
  FairQueue expensive_tasks_;
  int active_ = 0;  // tasks running and events being handled
  int idle_ = 0;    // workers waiting on the queue
  bool receiving_ = false;
  bool stopping_ = false;    // Stop() ran: no new tasks
  bool queue_shut_ = false;  // the completion queue is shut down: no alarms
  bool lane_ends_ = false;   // the expensive lane's threads end when idle
};

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_WORK_POOL_H_
