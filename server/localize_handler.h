#ifndef PALLETDOCK_SERVER_LOCALIZE_HANDLER_H_
#define PALLETDOCK_SERVER_LOCALIZE_HANDLER_H_

#include <grpcpp/grpcpp.h>

#include <cstddef>

#include "palletdock/v1/palletdock_service.pb.h"
#include "server/localize_job.h"
#include "server/pool_call.h"
#include "server/rpc_handler.h"

namespace palletdock::server {

// The Localize RPC, one handler per call: translate and check the call
// once (PrepareLocalizeJob), localize on the work pool (on the expensive lane when
// LocalizeWorkUnits is above expensive_lane.work_units), translate back. The search stops when the
// call's cancel flag rises (a cancel or a passed deadline).
class LocalizeHandler final : public RpcHandler<v1::LocalizeCall, v1::LocalizeReply> {
 public:
  // A request of more bytes than this is parsed and checked on the work
  // pool's expensive lane (8 MB of beams take milliseconds that the event
  // loop owes every other call); typical calls are tens of KB.
  static constexpr size_t kLargeRequestBytes = 1 << 20;

  LocalizeHandler(const ServiceParts& parts, RpcCall* call) : RpcHandler("Localize", parts, call) {}

  void OnMessage(grpc::ByteBuffer* message) override;

 protected:
  void OnRequest(const v1::LocalizeCall& request) override;

 private:
  // The localization's outcome (on the worker): the reply, or the error.
  void Answer(PoolOutcome<StatusOr<LocalizeResult>> outcome, const LocalizeJob& job);
};

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_LOCALIZE_HANDLER_H_
