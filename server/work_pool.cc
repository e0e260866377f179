#include "server/work_pool.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <utility>

namespace palletdock::server {
namespace {

// Best effort: where the call is refused the thread keeps the normal
// priority.
void LowerThisThreadsPriority(int niceness) {
  const auto thread = static_cast<id_t>(syscall(SYS_gettid));
  const int inherited = getpriority(PRIO_PROCESS, thread);  // -1 is a valid nice value too
  (void)setpriority(PRIO_PROCESS, thread, std::min(19, inherited + niceness));
}

}  // namespace

thread_local bool WorkPool::on_expensive_lane_ = false;

WorkPool::WorkPool(int threads, int capacity, MetricsSink* metrics, ExpensiveLane lane)
    : thread_count_(threads), capacity_(capacity), metrics_(metrics), lane_(lane) {}

WorkPool::~WorkPool() { Stop(); }

void WorkPool::Start() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (started_ || stopping_) return;
    started_ = true;
  }
  // Workers run batch work (localizations of milliseconds) while the event
  // loop's threads answer the live Dock streams, whose commands must leave
  // within milliseconds of the odometry. A lower scheduling priority for
  // the workers lets a waking loop thread preempt a localization at once
  // instead of waiting for its time slice; the workers still get every
  // cycle the loop leaves.
  for (int i = 0; i < thread_count_; ++i)
    threads_.emplace_back([this] {
      Run(&tasks_, &task_ready_, kWorkerNiceness, "palletdock_work_queue_depth",
          "palletdock_work_busy_workers");
    });
  for (int i = 0; i < lane_.threads; ++i)
    threads_.emplace_back([this] {
      on_expensive_lane_ = true;
      Run(&expensive_tasks_, &expensive_ready_, kExpensiveNiceness,
          "palletdock_work_expensive_queue_depth", "palletdock_work_expensive_busy");
    });
}

void WorkPool::Stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopping_) return;  // Stop() ran
    stopping_ = true;
  }
  task_ready_.notify_all();
  expensive_ready_.notify_all();
  for (std::thread& thread : threads_) thread.join();
  // Never started: what was queued runs here.
  for (FairQueue* queue : {&tasks_, &expensive_tasks_})
    for (std::function<void()>& task : queue->TakeAll()) task();
}

bool WorkPool::TrySubmit(std::function<void()> task, const WorkClass& work) {
  if (work.expensive && on_expensive_lane_) {
    task();  // inside the lane's task, which counts as busy already
    return true;
  }
  FairQueue& queue = work.expensive ? expensive_tasks_ : tasks_;
  const int capacity = work.expensive ? lane_.capacity : capacity_;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (static_cast<int>(queue.size()) >= capacity || stopping_) {
      metrics_->Increment("palletdock_work_rejected_total", {});
      return false;
    }
    queue.Push(work.client, std::move(task));
  }
  if (work.expensive) {
    expensive_ready_.notify_one();
    metrics_->Increment("palletdock_work_expensive_total", {});
    metrics_->AddToGauge("palletdock_work_expensive_queue_depth", {}, 1.0);
  } else {
    task_ready_.notify_one();
    metrics_->AddToGauge("palletdock_work_queue_depth", {}, 1.0);
  }
  return true;
}

void WorkPool::Run(FairQueue* queue, std::condition_variable* ready, int niceness,
                   const char* depth_gauge, const char* busy_gauge) {
  LowerThisThreadsPriority(niceness);
  for (;;) {
    std::function<void()> task;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      ready->wait(lock, [&] { return !queue->empty() || stopping_; });
      if (!queue->Pop(&task)) break;  // empty and stopping: the thread ends
    }
    metrics_->AddToGauge(depth_gauge, {}, -1.0);
    metrics_->AddToGauge(busy_gauge, {}, 1.0);
    task();
    metrics_->AddToGauge(busy_gauge, {}, -1.0);
  }
}

}  // namespace palletdock::server
