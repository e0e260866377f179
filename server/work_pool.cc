#include "server/work_pool.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <utility>

namespace palletdock::server {

WorkPool::WorkPool(int threads, int capacity, MetricsSink* metrics)
    : capacity_(capacity), metrics_(metrics) {
  for (int i = 0; i < threads; ++i) threads_.emplace_back([this] { Run(); });
}

WorkPool::~WorkPool() { Stop(); }

void WorkPool::Stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  for (std::thread& t : threads_)
    if (t.joinable()) t.join();
}

bool WorkPool::TrySubmit(std::function<void()> task) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (static_cast<int>(queue_.size()) >= capacity_ || stopping_) {
      metrics_->Increment("palletdock_work_rejected_total", {});
      return false;
    }
    queue_.push_back(std::move(task));
  }
  metrics_->AddToGauge("palletdock_work_queue_depth", {}, 1.0);
  wake_.notify_one();
  return true;
}

void WorkPool::Run() {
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
  for (;;) {
    std::function<void()> task;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
      if (queue_.empty()) return;
      task = std::move(queue_.front());
      queue_.pop_front();
    }
    metrics_->AddToGauge("palletdock_work_queue_depth", {}, -1.0);
    metrics_->AddToGauge("palletdock_work_busy_workers", {}, 1.0);
    task();
    metrics_->AddToGauge("palletdock_work_busy_workers", {}, -1.0);
  }
}

}  // namespace palletdock::server
