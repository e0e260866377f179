#include "server/work_pool.h"

#include <grpcpp/alarm.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <utility>

#include "server/completion_event.h"

namespace palletdock::server {

struct WorkPool::Worker {
  WorkPool* pool = nullptr;
  std::thread thread;
  // Own thread only:
  bool taking_arrival = false;                      // handling an event taken while idle
  bool looking = false;                             // handling events taken while busy
  bool wake_after_look = false;                     // took a wake meant for an idle worker
  std::chrono::steady_clock::time_point last_look;  // at the queue, while busy
};

// Tells an idle worker that a task waits: an alarm due now on the queue.
class WorkPool::WakeEvent final : public CompletionEvent {
 public:
  explicit WakeEvent(WorkPool* pool) : pool_(pool) {}
  void Complete(bool ok) override {
    // A busy worker's look may take the wake before the idle worker it was
    // for: then it is passed on, or that worker would sleep beside the task.
    // (After the look, so that it cannot take its own wake again.)
    Worker* self = current_worker_;
    if (ok && self != nullptr && self->looking)
      self->wake_after_look = true;
    else if (ok && (self == nullptr || !self->taking_arrival))
      pool_->WakeIdleWorker();
    delete this;
  }
  grpc::Alarm alarm;

 private:
  WorkPool* pool_;
};

thread_local WorkPool::Worker* WorkPool::current_worker_ = nullptr;
thread_local bool WorkPool::on_expensive_lane_ = false;

WorkPool::WorkPool(int threads, int capacity, MetricsSink* metrics, ExpensiveLane lane)
    : thread_count_(threads), capacity_(capacity), metrics_(metrics), lane_(lane) {}

WorkPool::~WorkPool() { Stop(); }

void WorkPool::Start(std::unique_ptr<grpc::ServerCompletionQueue> queue,
                     RequestCalls request_calls) {
  request_calls_ = std::move(request_calls);
  queue_ = std::move(queue);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    receiving_ = true;
    AskForCalls();
    for (int i = 0; i < thread_count_; ++i) {
      workers_.push_back(std::make_unique<Worker>());
      workers_.back()->pool = this;
    }
  }
  for (const auto& worker : workers_)
    worker->thread = std::thread([this, w = worker.get()] { RunWorker(w); });
  for (int i = 0; i < lane_.threads; ++i)
    expensive_threads_.emplace_back([this] { RunExpensive(); });
}

void WorkPool::StopReceiving() {
  std::lock_guard<std::mutex> lock(mutex_);
  receiving_ = false;
}

void WorkPool::Stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopping_) return;  // Stop() ran
    stopping_ = true;
    receiving_ = false;
  }
  if (queue_) {
    // The work left ends (its calls were cancelled by the server's
    // Shutdown; the busy workers see that when they look at the queue),
    // the tasks left run, and no event is in a worker's hands.
    auto quiet = [this] {
      std::unique_lock<std::mutex> lock(mutex_);
      quiet_.wait(lock,
                  [this] { return active_ == 0 && tasks_.empty() && expensive_tasks_.empty(); });
    };
    quiet();
    // Events still on the queue (a call that arrived just before the
    // server shut down, which is answered UNAVAILABLE) are handled while the
    // queue takes operations; only done and sent events can follow them.
    void* tag = nullptr;
    bool ok = false;
    while (queue_->AsyncNext(&tag, &ok, gpr_inf_past(GPR_CLOCK_MONOTONIC)) ==
           grpc::CompletionQueue::GOT_EVENT) {
      EnterActive();
      static_cast<CompletionEvent*>(tag)->Complete(ok);
      LeaveActive();
    }
    quiet();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      queue_shut_ = true;
      lane_ends_ = true;
    }
    expensive_ready_.notify_all();
    // The workers take the events left, then run the tasks left, then end.
    queue_->Shutdown();
  }
  for (const auto& worker : workers_) worker->thread.join();
  for (std::thread& thread : expensive_threads_) thread.join();
  // Never started: what was queued runs here.
  for (FairQueue* queue : {&tasks_, &expensive_tasks_})
    for (std::function<void()>& task : queue->TakeAll()) task();
}

void WorkPool::AskForCalls() {
  if (receiving_) request_calls_(queue_.get());
}

void WorkPool::EnterActive() {
  std::lock_guard<std::mutex> lock(mutex_);
  ++active_;
}

void WorkPool::LeaveActive() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (--active_ == 0) quiet_.notify_all();
}

void WorkPool::Handle(void* tag, bool ok) {
  EnterActive();
  static_cast<CompletionEvent*>(tag)->Complete(ok);
  LeaveActive();
  // After an arrival: the next call (the request is used up).
  std::lock_guard<std::mutex> lock(mutex_);
  AskForCalls();
}

void WorkPool::WakeIdleWorker() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!tasks_.empty()) WakeIdleWorkerLocked();
}

void WorkPool::WakeIdleWorkerLocked() {
  // Set under the lock, so it is never set on a queue Stop() shut down. An
  // idle worker may take the task before its wake: the wake then finds
  // nothing and it waits again (never too few wakes, sometimes one more).
  if (idle_ == 0 || queue_shut_) return;
  auto* wake = new WakeEvent(this);
  wake->alarm.Set(queue_.get(), std::chrono::system_clock::now(), wake);
}

void WorkPool::RunTask(const std::function<void()>& task, const char* busy_gauge) {
  if (Worker* worker = current_worker_; worker != nullptr)
    worker->last_look = std::chrono::steady_clock::now();
  EnterActive();
  metrics_->AddToGauge(busy_gauge, {}, 1.0);
  task();
  metrics_->AddToGauge(busy_gauge, {}, -1.0);
  LeaveActive();
}

bool WorkPool::TrySubmit(std::function<void()> task, const WorkClass& work) {
  if (work.expensive && on_expensive_lane_) {
    task();  // inside the lane's task, which counts as busy already
    return true;
  }
  if (work.expensive) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (static_cast<int>(expensive_tasks_.size()) >= lane_.capacity || stopping_) {
        metrics_->Increment("palletdock_work_rejected_total", {});
        return false;
      }
      expensive_tasks_.Push(work.client, std::move(task));
    }
    expensive_ready_.notify_one();
    metrics_->Increment("palletdock_work_expensive_total", {});
    metrics_->AddToGauge("palletdock_work_expensive_queue_depth", {}, 1.0);
    return true;
  }
  Worker* self = current_worker_;
  if (self != nullptr && self->pool == this && self->taking_arrival) {
    self->taking_arrival = false;
    {
      // The next call may go to another idle worker while this one runs.
      std::lock_guard<std::mutex> lock(mutex_);
      AskForCalls();
    }
    RunTask(task);
    return true;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (static_cast<int>(tasks_.size()) >= capacity_ || stopping_) {
      metrics_->Increment("palletdock_work_rejected_total", {});
      return false;
    }
    tasks_.Push(work.client, std::move(task));
    WakeIdleWorkerLocked();
  }
  metrics_->AddToGauge("palletdock_work_queue_depth", {}, 1.0);
  return true;
}

void WorkPool::HandleEventsWhileBusy() {
  Worker* worker = current_worker_;
  if (worker == nullptr) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - worker->last_look < kLookInterval) return;
  worker->last_look = now;
  worker->pool->TakeEventsWithoutWaiting(worker);
}

void WorkPool::TakeEventsWithoutWaiting(Worker* worker) {
  void* tag = nullptr;
  bool ok = false;
  // A deadline long past, not "now": gRPC rounds deadlines up to the next
  // millisecond and would wait that long for an event.
  worker->looking = true;
  while (queue_->AsyncNext(&tag, &ok, gpr_inf_past(GPR_CLOCK_MONOTONIC)) ==
         grpc::CompletionQueue::GOT_EVENT)
    Handle(tag, ok);
  worker->looking = false;
  if (worker->wake_after_look) {
    worker->wake_after_look = false;
    WakeIdleWorker();
  }
}

void WorkPool::RunWorker(Worker* worker) {
  current_worker_ = worker;
  // Workers run batch work (localizations of milliseconds) while the gRPC
  // threads run the control loops of live Dock streams, whose commands must
  // leave within milliseconds of the odometry. A lower scheduling priority
  // for the workers lets a waking stream thread preempt a localization at
  // once instead of waiting for its time slice; the workers still get every
  // cycle the streams leave. Best effort: where the call is refused the
  // workers keep the normal priority.
  const auto thread = static_cast<id_t>(syscall(SYS_gettid));
  const int inherited = getpriority(PRIO_PROCESS, thread);  // -1 is a valid nice value too
  (void)setpriority(PRIO_PROCESS, thread, std::min(19, inherited + kWorkerNiceness));
  auto pop = [this](std::function<void()>* task) {
    std::lock_guard<std::mutex> lock(mutex_);
    return tasks_.Pop(task);
  };
  for (;;) {
    // The calls that arrived while every worker was busy go to the bounded
    // queue now (or are refused when it is full), behind the tasks already
    // there: calls wait there, never unbounded inside gRPC.
    TakeEventsWithoutWaiting(worker);
    std::function<void()> task;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (tasks_.Pop(&task)) {
        ++active_;  // with the pop, so that Stop() never sees it neither queued nor running
      } else {
        ++idle_;
      }
    }
    if (task) {
      metrics_->AddToGauge("palletdock_work_queue_depth", {}, -1.0);
      RunTask(task);
      LeaveActive();
      continue;
    }
    void* tag = nullptr;
    bool ok = false;
    const bool got = queue_->Next(&tag, &ok);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      --idle_;
    }
    if (!got) break;  // shut down by Stop()
    worker->taking_arrival = true;
    Handle(tag, ok);
    worker->taking_arrival = false;
  }
  std::function<void()> task;
  while (pop(&task)) {
    metrics_->AddToGauge("palletdock_work_queue_depth", {}, -1.0);
    RunTask(task);
  }
  current_worker_ = nullptr;
}

void WorkPool::RunExpensive() {
  // Below the workers (see kExpensiveNiceness); best effort, as theirs.
  const auto thread = static_cast<id_t>(syscall(SYS_gettid));
  const int inherited = getpriority(PRIO_PROCESS, thread);
  (void)setpriority(PRIO_PROCESS, thread, std::min(19, inherited + kExpensiveNiceness));
  on_expensive_lane_ = true;
  for (;;) {
    std::function<void()> task;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      expensive_ready_.wait(lock, [this] { return !expensive_tasks_.empty() || lane_ends_; });
      if (!expensive_tasks_.Pop(&task)) break;  // empty: the lane ends
      ++active_;                                // with the pop, as in RunWorker
    }
    metrics_->AddToGauge("palletdock_work_expensive_queue_depth", {}, -1.0);
    RunTask(task, "palletdock_work_expensive_busy");
    LeaveActive();
  }
}

}  // namespace palletdock::server
