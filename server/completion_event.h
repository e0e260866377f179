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

// An event that calls a member function of its owner (a call's arrival,
// read, write, end).
template <typename Owner>
class MemberEvent final : public CompletionEvent {
 public:
  MemberEvent(Owner* owner, void (Owner::*handler)(bool)) : owner_(owner), handler_(handler) {}
  void Complete(bool ok) override { (owner_->*handler_)(ok); }

 private:
  Owner* owner_;
  void (Owner::*handler_)(bool);
};

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_COMPLETION_EVENT_H_
