#ifndef PALLETDOCK_PROTO_CONVERT_DOCKING_ADAPTER_H_
#define PALLETDOCK_PROTO_CONVERT_DOCKING_ADAPTER_H_

#include <optional>

#include "core/docking/docking_events.h"
#include "palletdock/v1/palletdock_service.pb.h"

namespace palletdock {

v1::DockState DockStateToProto(DockingState state);
// The state of a proto code; nullopt for DOCK_STATE_UNSPECIFIED and unknown codes.
std::optional<DockingState> DockStateFromProto(v1::DockState state);
v1::DockEndCause DockEndCauseToProto(DockEndCause cause);
// kNone for DOCK_END_CAUSE_UNSPECIFIED and unknown codes.
DockEndCause DockEndCauseFromProto(v1::DockEndCause cause);

// One event of a docking session as the DockResponse the truck is sent
// (docs/api.md's Dock protocol); a path is sampled every 5 cm with its
// planned speeds.
v1::DockResponse DockingEventToProto(const DockingEvent& event);

}  // namespace palletdock

#endif  // PALLETDOCK_PROTO_CONVERT_DOCKING_ADAPTER_H_
