#ifndef PALLETDOCK_SERVER_WORK_POOL_H_
#define PALLETDOCK_SERVER_WORK_POOL_H_

#include <grpcpp/grpcpp.h>

#include <chrono>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "core/common/metrics_sink.h"

namespace palletdock::server {

// A fixed set of worker threads behind a bounded queue: the heavy work
// (localizations, plans) runs here, so its concurrency is the number of
// cores however many calls arrive, and a full queue refuses new work at once
// instead of letting it pile up behind work that will miss its deadline.
//
// Each worker waits on its own gRPC completion queue, on which the service
// asks for the next Localize call while the worker is idle. The worker that
// takes a call from its queue runs it there and then (TrySubmit from the
// call's arrival runs the work inline), so an idle server answers without a
// thread hand-off. One more thread, the receiver, asks for calls on a queue
// of its own only while every worker is busy: those wait in the bounded
// queue, or are refused at once when it is full. Other work (PlanPath, Dock
// streams' localizations) is queued and wakes an idle worker.
//
// A call's later events (a cancel, its answer sent) come to the queue it
// arrived on; a worker busy with work looks at its queue every
// kCancelLookInterval (HandleEventsWhileBusy), so a cancelled search stops
// within that.
class WorkPool {
 public:
  // Asks gRPC for the next calls on `queue` (unless asked for already).
  using RequestCalls = std::function<void(grpc::ServerCompletionQueue* queue)>;

  // `threads` >= 1, `capacity` >= 0 waiting tasks. Queue depth, busy workers
  // and rejections go to `metrics` (palletdock_work_queue_depth,
  // palletdock_work_busy_workers, palletdock_work_rejected_total); it must
  // outlive the pool. No thread runs before Start.
  WorkPool(int threads, int capacity, MetricsSink* metrics);
  // Stop()s.
  ~WorkPool();

  WorkPool(const WorkPool&) = delete;
  WorkPool& operator=(const WorkPool&) = delete;

  // Starts the workers. `queues` holds threads() + 1 completion queues from
  // the server's builder: one per worker, then the receiver's (added as not
  // frequently polled, so gRPC never makes it a connection's first choice).
  // `request_calls` must be safe to call from any thread.
  void Start(std::vector<std::unique_ptr<grpc::ServerCompletionQueue>> queues,
             RequestCalls request_calls);

  // No more calls are asked for: before the server shuts down.
  void StopReceiving();

  // Refuses new tasks, runs the queued ones to their end, shuts the
  // completion queues down and joins the threads (after the server's
  // Shutdown and Wait). Afterwards no task runs: what they reference may be
  // destroyed. Idempotent.
  void Stop();

  // Runs `task` at once when called from a worker handling the arrival of a
  // call it took while idle; otherwise queues it, false (and the task is
  // dropped) when `capacity` tasks already wait. Tasks must not throw.
  bool TrySubmit(std::function<void()> task);

  // From work running on a worker: handles the events that reached the
  // worker's completion queue meanwhile (a cancel raises its call's flag; a
  // call that arrived goes to the queue or is refused), at most once per
  // look interval of the work. Anywhere else it does nothing. The
  // localizers' cancel checks call it between generations.
  static void HandleEventsWhileBusy();

  int threads() const { return thread_count_; }
  int capacity() const { return capacity_; }

 private:
  struct Worker;
  class WakeEvent;

  // Added to the process's nice value for the worker threads (Linux
  // per-thread priority; see RunWorker()).
  static constexpr int kWorkerNiceness = 5;
  // How often a busy worker looks at its completion queue. Looking costs
  // little (measured: every 1 ms lost about 1 % of the throughput, every
  // 10 ms nothing measurable). Running a call that arrived on its queue, it
  // looks for a cancel, and most localizations end before the first look;
  // running queued work while a call may still arrive on its queue (asked
  // for while it was idle), it looks often, so such a call moves on to an
  // idle worker within a millisecond.
  static constexpr std::chrono::milliseconds kCancelLookInterval{10};
  static constexpr std::chrono::milliseconds kArrivalLookInterval{1};

  void RunWorker(Worker* worker);
  void RunReceiver();
  // Runs `task` on the calling worker, counted busy.
  void RunTask(const std::function<void()>& task);
  // A worker is about to run work: when none is idle any more, the receiver
  // asks for the calls that arrive meanwhile.
  void OnWorkerBusy();
  bool AnyWorkerIdle() const;  // mutex_ held

  // The worker the calling thread is, if any.
  static thread_local Worker* current_worker_;

  const int thread_count_;
  const int capacity_;
  MetricsSink* const metrics_;
  RequestCalls request_calls_;
  std::vector<std::unique_ptr<grpc::ServerCompletionQueue>> queues_;
  std::vector<std::unique_ptr<Worker>> workers_;
  grpc::ServerCompletionQueue* receiver_queue_ = nullptr;
  std::thread receiver_thread_;

  std::mutex mutex_;
  std::deque<std::function<void()>> tasks_;
  bool receiving_ = false;
  bool stopping_ = false;  // Stop() ran: no new tasks
};

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_WORK_POOL_H_
