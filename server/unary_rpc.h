#ifndef PALLETDOCK_SERVER_UNARY_RPC_H_
#define PALLETDOCK_SERVER_UNARY_RPC_H_

#include <grpcpp/grpcpp.h>
#include <grpcpp/support/async_unary_call.h>

#include <atomic>
#include <functional>
#include <memory>

#include "server/call_ledger.h"
#include "server/completion_event.h"
#include "server/rpc_call.h"

namespace palletdock::server {

// One unary call on gRPC's async API, from asking gRPC for it to its end;
// every event of it comes to the event loop's queue. The request is asked
// for raw (the service's WithRawMethod_) and parsed by the handler
// (RpcHandler), so that a malformed one is answered, counted and logged
// like any other call, and so that the handler may choose the thread that
// parses a large one. The call deletes itself once its answer has left and
// gRPC reports it done.
class UnaryRpc final : public RpcCall {
 public:
  using Responder = grpc::ServerAsyncResponseWriter<grpc::ByteBuffer>;
  // The generated Request<Method> of the raw async service, bound to it.
  using RequestFn = std::function<void(grpc::ServerContext*, grpc::ByteBuffer*, Responder*,
                                       grpc::ServerCompletionQueue*, void* tag)>;
  using HandlerFactory = std::function<std::unique_ptr<RpcReceiver>(RpcCall*)>;
  struct Method {
    RequestFn request;
    HandlerFactory make_handler;
    CallLedger* ledger = nullptr;
    grpc::ServerCompletionQueue* queue = nullptr;
  };

  // Asks gRPC for the method's next call (unless the ledger stopped
  // receiving); when it arrives the next is asked for and a handler made.
  // `method` must outlive every call.
  static void Await(const Method* method);

  UnaryRpc(const UnaryRpc&) = delete;
  UnaryRpc& operator=(const UnaryRpc&) = delete;

  grpc::ServerContext* context() override { return &context_; }
  std::shared_ptr<const std::atomic<bool>> cancelled() const override { return cancelled_; }
  void Write(grpc::ByteBuffer message, std::function<void()> written) override;
  bool writable() const override { return true; }
  void Close(const grpc::Status& status) override;

 private:
  explicit UnaryRpc(const Method* method);
  ~UnaryRpc() override;

  void Arrived(bool ok);
  void Done(bool ok);
  void Finished(bool ok);
  // Drops one of the references below; the last deletes the call.
  void Release();

  const Method* method_;
  std::shared_ptr<std::atomic<bool>> cancelled_ = std::make_shared<std::atomic<bool>>(false);
  grpc::ServerContext context_;
  grpc::ByteBuffer request_;
  grpc::ByteBuffer reply_;
  Responder responder_{&context_};
  std::unique_ptr<RpcReceiver> handler_;
  MemberEvent<UnaryRpc> arrived_{this, &UnaryRpc::Arrived};
  MemberEvent<UnaryRpc> done_{this, &UnaryRpc::Done};
  MemberEvent<UnaryRpc> finished_{this, &UnaryRpc::Finished};
  // The arrival's event while it is handled, the done event, and the
  // answer's (from the arrival until the answer has left: a cancelled
  // call's done event may come while its work still waits for a worker).
  std::atomic<int> references_{3};
};

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_UNARY_RPC_H_
