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
  grpc::ServerCompletionQueue* queue = nullptr;
  std::thread thread;
  bool idle = false;            // waiting for an event of its queue; under mutex_
  bool taking_arrival = false;  // handling an event taken while idle; own thread only
  // A call may arrive on its queue: asked for since its last call came.
  // Own thread only (a hint for how often to look, not a guarantee).
  bool asked = false;
  std::chrono::steady_clock::duration look_interval{};  // while busy
  std::chrono::steady_clock::time_point last_look;      // at its queue, while busy
};

// Tells an idle worker that a task waits: an alarm due now on its queue.
class WorkPool::WakeEvent final : public CompletionEvent {
 public:
  void Complete(bool /*ok*/) override { delete this; }
  grpc::Alarm alarm;
};

thread_local WorkPool::Worker* WorkPool::current_worker_ = nullptr;

WorkPool::WorkPool(int threads, int capacity, MetricsSink* metrics)
    : thread_count_(threads), capacity_(capacity), metrics_(metrics) {}

WorkPool::~WorkPool() { Stop(); }

void WorkPool::Start(std::vector<std::unique_ptr<grpc::ServerCompletionQueue>> queues,
                     RequestCalls request_calls) {
  request_calls_ = std::move(request_calls);
  queues_ = std::move(queues);
  receiver_queue_ = queues_.back().get();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    receiving_ = true;
    for (int i = 0; i < thread_count_; ++i) {
      workers_.push_back(std::make_unique<Worker>());
      workers_.back()->pool = this;
      workers_.back()->queue = queues_[static_cast<size_t>(i)].get();
    }
  }
  for (const auto& worker : workers_)
    worker->thread = std::thread([this, w = worker.get()] { RunWorker(w); });
  receiver_thread_ = std::thread([this] { RunReceiver(); });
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
  // The workers take the events left, then run the tasks left, then end.
  for (const auto& queue : queues_) queue->Shutdown();
  for (const auto& worker : workers_) worker->thread.join();
  if (receiver_thread_.joinable()) receiver_thread_.join();
  // Never started: what was queued runs here.
  for (std::function<void()>& task : tasks_) task();
  tasks_.clear();
}

bool WorkPool::AnyWorkerIdle() const {
  return std::any_of(workers_.begin(), workers_.end(), [](const auto& w) { return w->idle; });
}

void WorkPool::OnWorkerBusy() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (receiving_ && !AnyWorkerIdle()) request_calls_(receiver_queue_);
}

void WorkPool::RunTask(const std::function<void()>& task) {
  if (Worker* worker = current_worker_; worker != nullptr) {
    worker->last_look = std::chrono::steady_clock::now();
    // A worker running queued work while a call may arrive on its queue
    // looks often, so that call moves on to an idle worker instead of
    // waiting for this work to end.
    worker->look_interval = worker->asked ? kArrivalLookInterval : kCancelLookInterval;
  }
  metrics_->AddToGauge("palletdock_work_busy_workers", {}, 1.0);
  task();
  metrics_->AddToGauge("palletdock_work_busy_workers", {}, -1.0);
}

bool WorkPool::TrySubmit(std::function<void()> task) {
  Worker* self = current_worker_;
  if (self != nullptr && self->pool == this && self->taking_arrival) {
    self->taking_arrival = false;
    self->asked = false;  // the call it asked for came: this one
    OnWorkerBusy();
    RunTask(task);
    return true;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (static_cast<int>(tasks_.size()) >= capacity_ || stopping_) {
      metrics_->Increment("palletdock_work_rejected_total", {});
      return false;
    }
    tasks_.push_back(std::move(task));
    // Set under the lock, so it is never set on a queue Stop() shut down.
    for (const auto& worker : workers_) {
      if (!worker->idle) continue;
      worker->idle = false;  // one wake per task
      auto* wake = new WakeEvent();
      wake->alarm.Set(worker->queue, std::chrono::system_clock::now(), wake);
      break;
    }
  }
  metrics_->AddToGauge("palletdock_work_queue_depth", {}, 1.0);
  return true;
}

void WorkPool::HandleEventsWhileBusy() {
  Worker* worker = current_worker_;
  if (worker == nullptr) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - worker->last_look < worker->look_interval) return;
  worker->last_look = now;
  void* tag = nullptr;
  bool ok = false;
  // A deadline long past, not "now": gRPC rounds deadlines up to the next
  // millisecond and would wait that long for an event.
  while (worker->queue->AsyncNext(&tag, &ok, gpr_inf_past(GPR_CLOCK_MONOTONIC)) ==
         grpc::CompletionQueue::GOT_EVENT)
    static_cast<CompletionEvent*>(tag)->Complete(ok);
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
    if (tasks_.empty()) return false;
    *task = std::move(tasks_.front());
    tasks_.pop_front();
    return true;
  };
  for (;;) {
    std::function<void()> task;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!tasks_.empty()) {
        task = std::move(tasks_.front());
        tasks_.pop_front();
      } else {
        worker->idle = true;
        // Under the lock: no call is asked for after StopReceiving returns.
        if (receiving_) {
          request_calls_(worker->queue);
          worker->asked = true;
        }
      }
    }
    if (task) {
      metrics_->AddToGauge("palletdock_work_queue_depth", {}, -1.0);
      OnWorkerBusy();
      RunTask(task);
      continue;
    }
    void* tag = nullptr;
    bool ok = false;
    const bool got = worker->queue->Next(&tag, &ok);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      worker->idle = false;
    }
    if (!got) break;  // shut down by Stop()
    worker->taking_arrival = true;
    static_cast<CompletionEvent*>(tag)->Complete(ok);
    worker->taking_arrival = false;
  }
  std::function<void()> task;
  while (pop(&task)) {
    metrics_->AddToGauge("palletdock_work_queue_depth", {}, -1.0);
    RunTask(task);
  }
  current_worker_ = nullptr;
}

void WorkPool::RunReceiver() {
  void* tag = nullptr;
  bool ok = false;
  while (receiver_queue_->Next(&tag, &ok)) {
    static_cast<CompletionEvent*>(tag)->Complete(ok);
    std::lock_guard<std::mutex> lock(mutex_);
    if (receiving_ && !AnyWorkerIdle()) request_calls_(receiver_queue_);
  }
}

}  // namespace palletdock::server
