#ifndef PALLETDOCK_SERVER_DOCK_LOCALIZATIONS_H_
#define PALLETDOCK_SERVER_DOCK_LOCALIZATIONS_H_

#include <vector>

#include "core/docking/docking_session.h"
#include "server/dock_session_slot.h"
#include "server/service_parts.h"

namespace palletdock::server {

// A Dock session's localizations on the work pool. They run beside the
// stream: the worker puts its result in the slot's mailbox, and the stream
// hands the mailbox to the session with the next message it takes (at sensor
// rate milliseconds away), so that only the stream's own callbacks touch the
// session and write to the stream.

// Queues `job` in the truck's turn, with the vision filter of the kept image
// nearest in time to its scans when the truck sends images; false when the
// pool's queue is full. It stops when the slot's `ended` flag rises.
bool SubmitDockLocalization(const ServiceParts& parts, const DockSessionSlot& slot,
                            SessionLocalization job);

// Hands the session of `slot` the localizations finished since the last call
// (each counted in the localization metrics and traced for the fleet page);
// the session's answers go to `events`.
void CollectDockLocalizations(MetricsSink* metrics, DockSessionSlot* slot,
                              std::vector<DockingEvent>* events);

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_DOCK_LOCALIZATIONS_H_
