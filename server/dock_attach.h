#ifndef PALLETDOCK_SERVER_DOCK_ATTACH_H_
#define PALLETDOCK_SERVER_DOCK_ATTACH_H_

#include <grpcpp/grpcpp.h>

#include <memory>
#include <vector>

#include "palletdock/v1/palletdock_service.pb.h"
#include "server/dock_session_slot.h"
#include "server/log.h"
#include "server/service_parts.h"

namespace palletdock::server {

// The first message of a Dock stream: a new session (start: checked,
// admitted by the truck's identity and rate limit, registered) or a parked
// one taken over (resume, with its token). On OK `slot` is the session
// attached to `context`'s stream and `out` receives the first answers (the
// session's token, its state); otherwise the stream ends with the status.
// `log` receives the truck and whether it resumed.
grpc::Status AttachDockStream(const ServiceParts& parts, grpc::ServerContext* context,
                              const v1::DockRequest& request,
                              std::shared_ptr<DockSessionSlot>* slot,
                              std::vector<v1::DockResponse>* out, LogFields* log);

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_DOCK_ATTACH_H_
