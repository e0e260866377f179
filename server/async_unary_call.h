#ifndef PALLETDOCK_SERVER_ASYNC_UNARY_CALL_H_
#define PALLETDOCK_SERVER_ASYNC_UNARY_CALL_H_

#include <grpcpp/grpcpp.h>

#include <atomic>
#include <functional>
#include <memory>
#include <utility>

#include "server/completion_event.h"

namespace palletdock::server {

// One unary call on gRPC's async API, from asking gRPC for it to its end.
//
// Why the async API: the thread that takes a call from its completion queue
// can also run it and send the answer, so a localization asked of an idle
// worker goes from the socket to the localizer and back without waking
// another thread. The callback API needed two hand-offs per call (gRPC's
// thread to a worker, and back for the call's end).
//
// All of a call's events (arrival, done or cancelled, answer sent) come to
// the completion queue it was asked for on, and any of the threads waiting
// on or looking at that queue may handle them (see WorkPool); the call
// deletes itself once its answer has left and gRPC reports it done.
//
// The call is asked for raw (the service's WithRawMethod_), and the request
// parsed here: gRPC's own parse failure of an async call answers INTERNAL
// "Unable to parse request" and asks for the next call without the service
// ever hearing of it, so such calls were neither counted nor logged. Here a
// malformed request is served like any other, with parsed() false. The
// serving function parses (Parse()), so that it can choose the thread that
// parses a large request (megabytes of beams cost milliseconds).
template <typename Request, typename Reply>
class AsyncUnaryCall {
 public:
  using Responder = grpc::ServerAsyncResponseWriter<grpc::ByteBuffer>;
  // The generated Request<Method> of the raw async service, bound to it.
  using RequestFn = std::function<void(grpc::ServerContext*, grpc::ByteBuffer*, Responder*,
                                       grpc::ServerCompletionQueue*, void* tag)>;
  using ServeFn = std::function<void(AsyncUnaryCall*)>;

  // Asks gRPC for the method's next call on `queue`; when it arrives,
  // `armed` is cleared (the next one may be asked for) and `serve` runs on
  // the thread that takes the arrival. If the server shuts down first,
  // nothing runs.
  static void Await(const RequestFn& request, const ServeFn* serve,
                    grpc::ServerCompletionQueue* queue, std::atomic<bool>* armed) {
    auto* call = new AsyncUnaryCall(serve, armed);
    call->context_.AsyncNotifyWhenDone(&call->done_);
    request(&call->context_, &call->raw_request_, &call->responder_, queue, &call->arrived_);
  }

  AsyncUnaryCall(const AsyncUnaryCall&) = delete;
  AsyncUnaryCall& operator=(const AsyncUnaryCall&) = delete;

  grpc::ServerContext* context() { return &context_; }
  // Bytes of the request as received, before Parse().
  size_t request_bytes() const { return request_bytes_; }
  // Parses the request (once, before request() and parsed() are used).
  void Parse() {
    parsed_ = grpc::SerializationTraits<Request>::Deserialize(&raw_request_, &request_).ok();
    raw_request_.Clear();
  }
  // False when the request's bytes were not a Request message.
  bool parsed() const { return parsed_; }
  const Request& request() const { return request_; }
  Reply* reply() { return &reply_; }

  // Raised once the client cancelled or the deadline passed (when a thread
  // of the queue sees the event). Shared so work may keep it beyond the
  // call's life.
  std::shared_ptr<const std::atomic<bool>> cancelled() const { return cancelled_; }

  // Sends the answer: the reply with OK, or the error status alone. Exactly
  // once; the call may be gone when it returns.
  void Finish(const grpc::Status& status) {
    grpc::ByteBuffer serialized;
    bool own = false;
    if (status.ok() && grpc::SerializationTraits<Reply>::Serialize(reply_, &serialized, &own).ok())
      responder_.Finish(serialized, status, &finished_);
    else if (status.ok())
      responder_.FinishWithError(
          grpc::Status(grpc::StatusCode::INTERNAL, "reply could not be serialized"), &finished_);
    else
      responder_.FinishWithError(status, &finished_);
  }

 private:
  class Event final : public CompletionEvent {
   public:
    Event(AsyncUnaryCall* call, void (AsyncUnaryCall::*handler)(bool))
        : call_(call), handler_(handler) {}
    void Complete(bool ok) override { (call_->*handler_)(ok); }

   private:
    AsyncUnaryCall* call_;
    void (AsyncUnaryCall::*handler_)(bool);
  };

  AsyncUnaryCall(const ServeFn* serve, std::atomic<bool>* armed)
      : serve_(serve), armed_(armed), cancelled_(std::make_shared<std::atomic<bool>>(false)) {}

  void Arrived(bool ok) {
    armed_->store(false);
    if (!ok) {  // no call came: the done event never does either
      delete this;
      return;
    }
    request_bytes_ = raw_request_.Length();
    (*serve_)(this);
  }
  void Done(bool /*ok*/) {
    cancelled_->store(context_.IsCancelled());
    Release();
  }
  void Finished(bool /*ok*/) { Release(); }
  // Each may come on another thread.
  void Release() {
    if (unreleased_.fetch_sub(1) == 1) delete this;
  }

  const ServeFn* serve_;
  std::atomic<bool>* armed_;
  std::shared_ptr<std::atomic<bool>> cancelled_;
  grpc::ServerContext context_;
  grpc::ByteBuffer raw_request_;
  size_t request_bytes_ = 0;
  bool parsed_ = false;
  Request request_;
  Reply reply_;
  Responder responder_{&context_};
  Event arrived_{this, &AsyncUnaryCall::Arrived};
  Event done_{this, &AsyncUnaryCall::Done};
  Event finished_{this, &AsyncUnaryCall::Finished};
  std::atomic<int> unreleased_{2};  // the done and the finished events
};

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_ASYNC_UNARY_CALL_H_
