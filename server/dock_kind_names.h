#ifndef PALLETDOCK_SERVER_DOCK_KIND_NAMES_H_
#define PALLETDOCK_SERVER_DOCK_KIND_NAMES_H_

#include "core/planning/docking_state.h"
#include "palletdock/v1/palletdock_service.pb.h"

namespace palletdock::server {

// The `kind` label of palletdock_stream_messages_received_total and
// palletdock_stream_messages_sent_total (docs/operations.md): "start",
// "odometry", ..., "empty" for a message of no kind.
const char* KindName(v1::DockRequest::KindCase kind);
const char* KindName(v1::DockResponse::KindCase kind);

// The `cause` label of palletdock_dockings_total (docs/operations.md): the
// end's code folded into docked, cancelled (from outside), idle, failure.
const char* DockingsCauseLabel(DockEndCause cause);

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_DOCK_KIND_NAMES_H_
