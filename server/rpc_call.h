#ifndef PALLETDOCK_SERVER_RPC_CALL_H_
#define PALLETDOCK_SERVER_RPC_CALL_H_

#include <grpcpp/grpcpp.h>

#include <atomic>
#include <functional>
#include <memory>

namespace palletdock::server {

// What a handler sees of its call, one of gRPC's async calls on the event
// loop's completion queue (UnaryRpc, StreamRpc). Any thread may use it; a
// handler's own calls are serialized by the transport (see RpcReceiver).
class RpcCall {
 public:
  virtual ~RpcCall() = default;

  virtual grpc::ServerContext* context() = 0;

  // Raised by the event loop once the call's done event says the client
  // cancelled, its deadline passed or the stream broke. Work reads it
  // between units (the localizer between generations); nothing calls back
  // into the loop. Shared so work may keep it beyond the call's life.
  virtual std::shared_ptr<const std::atomic<bool>> cancelled() const = 0;

  // Unary: the reply, sent by an OK Close. Stream: queued and written in
  // order; `written` runs (on a loop thread) once this message has left.
  virtual void Write(grpc::ByteBuffer message, std::function<void()> written) = 0;
  // False once a write failed (the stream broke).
  virtual bool writable() const = 0;

  // Ends the call with `status`, after the writes queued before. Once; the
  // call may be gone when it returns if called from outside its events.
  virtual void Close(const grpc::Status& status) = 0;
};

// The side of a handler its call drives, from the loop thread that took the
// event (or, for unary calls, whichever thread the handler hands its work
// to). A call never runs two of these at once.
class RpcReceiver {
 public:
  virtual ~RpcReceiver() = default;
  // The call arrived. Unary: `request` holds its bytes. Stream: null; its
  // messages follow through OnMessage.
  virtual void OnArrival(grpc::ByteBuffer* request) = 0;
  // A stream's next message.
  virtual void OnMessage(grpc::ByteBuffer* message) = 0;
  // A stream's reads ended: the client closed its side, or (cancelled()
  // raised) the stream broke. The handler must Close.
  virtual void OnReadsDone() = 0;
};

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_RPC_CALL_H_
