#include "server/event_loop.h"

#include <utility>

#include "server/completion_event.h"

namespace palletdock::server {

EventLoop::~EventLoop() { Stop(); }

void EventLoop::Start(std::unique_ptr<grpc::ServerCompletionQueue> queue) {
  queue_ = std::move(queue);
  for (int i = 0; i < thread_count_; ++i) threads_.emplace_back([this] { Run(); });
}

void EventLoop::Stop() {
  if (stopped_ || !queue_) return;
  stopped_ = true;
  queue_->Shutdown();
  for (std::thread& thread : threads_) thread.join();
  // Never started: the queue is drained here.
  void* tag = nullptr;
  bool ok = false;
  while (threads_.empty() && queue_->Next(&tag, &ok))
    static_cast<CompletionEvent*>(tag)->Complete(ok);
}

void EventLoop::Run() {
  void* tag = nullptr;
  bool ok = false;
  while (queue_->Next(&tag, &ok)) static_cast<CompletionEvent*>(tag)->Complete(ok);
}

}  // namespace palletdock::server
