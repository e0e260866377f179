#include "server/unary_rpc.h"

#include <utility>

namespace palletdock::server {

void UnaryRpc::Await(const Method* method) {
  if (!method->ledger->receiving()) return;
  auto* call = new UnaryRpc(method);
  call->context_.AsyncNotifyWhenDone(&call->done_);
  method->request(&call->context_, &call->request_, &call->responder_, method->queue,
                  &call->arrived_);
}

UnaryRpc::UnaryRpc(const Method* method) : method_(method) { method_->ledger->CallMade(); }

UnaryRpc::~UnaryRpc() { method_->ledger->CallGone(); }

void UnaryRpc::Arrived(bool ok) {
  if (!ok) {  // no call came (the server shuts down): the done event never does either
    delete this;
    return;
  }
  Await(method_);  // the next one, while this one is served
  handler_ = method_->make_handler(this);
  handler_->OnArrival(&request_);
  Release();
}

void UnaryRpc::Write(grpc::ByteBuffer message, std::function<void()> /*written*/) {
  reply_ = std::move(message);
}

void UnaryRpc::Close(const grpc::Status& status) {
  if (status.ok())
    responder_.Finish(reply_, status, &finished_);
  else
    responder_.FinishWithError(status, &finished_);
}

void UnaryRpc::Done(bool /*ok*/) {
  // Valid now that the done event came (the async API's rule).
  cancelled_->store(context_.IsCancelled());
  Release();
}

void UnaryRpc::Finished(bool /*ok*/) { Release(); }

void UnaryRpc::Release() {
  if (references_.fetch_sub(1) == 1) delete this;
}

}  // namespace palletdock::server
