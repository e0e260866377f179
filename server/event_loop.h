#ifndef PALLETDOCK_SERVER_EVENT_LOOP_H_
#define PALLETDOCK_SERVER_EVENT_LOOP_H_

#include <grpcpp/grpcpp.h>

#include <memory>
#include <thread>
#include <vector>

namespace palletdock::server {

// The server's one completion queue and the threads that take its events:
// every event of every call of palletdock.v1.Palletdock (an arrival, a
// stream's read or write, an answer sent, a call done or cancelled) is a
// CompletionEvent run on one of these threads. Their work is short (parse,
// check, hand the heavy part to the WorkPool, a docking session's step), so
// a cancel or a new call is seen at once however busy the workers are: the
// cancel raises the call's flag here, and the work polls that flag.
//
// More threads than cores, so that a longer step (a docking session's path
// plan of milliseconds, a resume waiting for its old stream to let go) does
// not hold every other stream's messages; they run at the process's
// priority, above the workers (see WorkPool).
class EventLoop {
 public:
  explicit EventLoop(int threads) : thread_count_(threads) {}
  // Stop()s.
  ~EventLoop();

  EventLoop(const EventLoop&) = delete;
  EventLoop& operator=(const EventLoop&) = delete;

  // Takes `queue`, one from the server's builder, and starts the threads.
  void Start(std::unique_ptr<grpc::ServerCompletionQueue> queue);
  grpc::ServerCompletionQueue* queue() const { return queue_.get(); }

  // Shuts the queue down, handles the events left and joins the threads.
  // gRPC aborts the process on an operation started after the queue's
  // shutdown, so the caller calls this once no call is left (the server shut
  // down and every call object is gone, CallLedger::WaitCallsGone).
  // Idempotent.
  void Stop();

  int threads() const { return thread_count_; }

 private:
  void Run();

  const int thread_count_;
  std::unique_ptr<grpc::ServerCompletionQueue> queue_;
  std::vector<std::thread> threads_;
  bool stopped_ = false;
};

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_EVENT_LOOP_H_
