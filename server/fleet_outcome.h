#ifndef PALLETDOCK_SERVER_FLEET_OUTCOME_H_
#define PALLETDOCK_SERVER_FLEET_OUTCOME_H_

#include <string>

#include "server/session_trace.h"

namespace palletdock::server {

// Where a docking stands or how it ended, as one code for the fleet page
// (fleet.json's trucks[].outcome, docs/api.md), which maps each code to
// plain words. The one place that derives it: today from what the session
// reports (its state and the state change's reason, which the session
// writes in a fixed form, and why the registry dropped it); a typed end
// cause from the docking session replaces the reason's text here alone.
//
// Live: "localizing", "docking" (following or final approach), "parked".
// Ended: "docked", "pallet_not_found", "no_docking_goal", "no_path",
// "controller_failed", "cancelled_by_truck", "stream_closed",
// "idle_timeout", "rate_limited", "bad_input", "not_resumed", "replaced",
// and "aborted" for any other abort.
std::string FleetOutcome(const TruckView& truck);

// Whether `outcome` is an end (a code other than the three live ones).
bool IsEndOutcome(const std::string& outcome);

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_FLEET_OUTCOME_H_
