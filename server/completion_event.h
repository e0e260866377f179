#ifndef PALLETDOCK_SERVER_COMPLETION_EVENT_H_
#define PALLETDOCK_SERVER_COMPLETION_EVENT_H_

namespace palletdock::server {

// What a tag on a gRPC completion queue stands for: every tag the server
// puts on its queues is one of these, so whichever thread takes it from a
// queue can act on it without knowing what it is (a call arrived, a call
// ended or was cancelled, an answer left, a worker was woken).
class CompletionEvent {
 public:
  virtual ~CompletionEvent() = default;
  // `ok` is gRPC's: false when the operation failed (for a requested call:
  // the server is shutting down and no call came).
  virtual void Complete(bool ok) = 0;
};

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_COMPLETION_EVENT_H_
