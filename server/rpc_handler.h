#ifndef PALLETDOCK_SERVER_RPC_HANDLER_H_
#define PALLETDOCK_SERVER_RPC_HANDLER_H_

#include <grpcpp/grpcpp.h>
#include <grpcpp/impl/codegen/proto_utils.h>

#include <chrono>
#include <functional>
#include <string>
#include <utility>

#include "server/grpc_status.h"
#include "server/log.h"
#include "server/malformed_request.h"
#include "server/rpc_call.h"
#include "server/service_parts.h"

namespace palletdock::server {

// The base of every handler of palletdock.v1.Palletdock, in the shape of
// Cartographer's async_grpc RpcHandler: one object per call, that is told of
// each request (OnRequest), answers (Send) and ends the call (Finish). What
// every call shares is done here once: the drain's count of calls in flight,
// unary admission, parsing the raw bytes (a message that is not a Request
// is answered INVALID_ARGUMENT, counted and logged, instead of gRPC's
// INTERNAL "Unable to parse request"), and the end's count, latency and log
// line (CallLedger::Record).
//
// Threads: OnRequest and OnReadsDone run on an event loop thread, one at a
// time per call. A unary handler may hand its work to the pool and Finish
// from the worker; it must not touch itself after Finish there (the call
// may be gone). A stream handler writes only from its own callbacks.
template <typename Request, typename Reply>
class RpcHandler : public RpcReceiver {
 public:
  RpcHandler(const char* rpc, const ServiceParts& parts, RpcCall* call)
      : rpc_(rpc), parts_(parts), call_(call) {}

  void OnArrival(grpc::ByteBuffer* request) final {
    started_ = std::chrono::steady_clock::now();
    if (!parts_.ledger->Enter()) {
      Finish(grpc::Status(grpc::StatusCode::UNAVAILABLE, "server is shutting down"));
      return;
    }
    entered_ = true;
    if (grpc::Status admitted = Admit(); !admitted.ok()) {
      Finish(admitted);
      return;
    }
    OnStart();
    if (request != nullptr) OnMessage(request);
  }

  // Parses and hands the request to OnRequest, or OnMalformed.
  void OnMessage(grpc::ByteBuffer* message) override {
    Request request;
    const bool parsed = grpc::SerializationTraits<Request>::Deserialize(message, &request).ok();
    message->Clear();
    if (parsed)
      OnRequest(request);
    else
      OnMalformed();
  }

  void OnReadsDone() override {
    Finish(grpc::Status(grpc::StatusCode::CANCELLED, "the client ended the call"));
  }

 protected:
  virtual void OnRequest(const Request& request) = 0;

  // Before the first request: the admission of a unary call (a truck
  // certificate's request bucket); a refusal ends the call with it.
  virtual grpc::Status Admit() { return parts_.ledger->AdmitUnary(rpc_, *context(), &log_); }
  // After admission, before the first request.
  virtual void OnStart() {}
  // The bytes of a request were not a Request.
  virtual void OnMalformed() {
    log_.emplace_back("malformed", "yes");
    Finish(MalformedRequest(rpc_, Request::descriptor()->full_name(), parts_.metrics));
  }

  // Unary: the reply an OK Finish sends. Stream: the next message; `written`
  // runs once it has left.
  void Send(const Reply& reply, std::function<void()> written = nullptr) {
    grpc::ByteBuffer bytes;
    bool own = false;
    if (grpc::SerializationTraits<Reply>::Serialize(reply, &bytes, &own).ok())
      call_->Write(std::move(bytes), std::move(written));
    else
      unserializable_ = true;
  }

  // Ends the call (once): counted, timed and logged with log(), then sent.
  void Finish(const grpc::Status& status) {
    if (finished_) return;
    finished_ = true;
    grpc::Status answer = SafeStatus(status);
    if (answer.ok() && unserializable_)
      answer = grpc::Status(grpc::StatusCode::INTERNAL, "reply could not be serialized");
    // Counted and logged before the answer leaves: a client that has its
    // answer finds it in /metrics.
    parts_.ledger->Record(rpc_, context()->peer(), elapsed_seconds(), answer, std::move(log_));
    if (entered_) parts_.ledger->Leave();
    call_->Close(answer);
  }

  // Ends the call with core's status, in gRPC's codes (ToGrpcStatus).
  void Finish(const Status& status) { Finish(ToGrpcStatus(status)); }

  // Seconds since the call arrived.
  double elapsed_seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  }

  grpc::ServerContext* context() { return call_->context(); }
  RpcCall* call() { return call_; }
  const ServiceParts& parts() const { return parts_; }
  // The fields of the call's log line.
  LogFields& log() { return log_; }
  bool finished() const { return finished_; }

 private:
  const char* const rpc_;
  const ServiceParts parts_;
  RpcCall* const call_;
  std::chrono::steady_clock::time_point started_;
  LogFields log_;
  bool entered_ = false;
  bool finished_ = false;
  bool unserializable_ = false;
};

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_RPC_HANDLER_H_
