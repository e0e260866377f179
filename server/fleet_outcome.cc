#include "server/fleet_outcome.h"

#include <utility>
#include <vector>

namespace palletdock::server {
namespace {

// The page's code for a docking's end cause (DockEndCause's name, as the
// session reports it): the page keeps one set of words per outcome.
std::string OutcomeOfCause(const std::string& cause) {
  if (cause == "cancelled") return "cancelled_by_truck";
  if (cause == "stream_ended") return "stream_closed";
  if (cause == "timeout" || cause == "tracking_error" || cause == "invalid_estimate")
    return "controller_failed";
  if (cause == "replan_failed") return "no_path";
  return cause;  // docked, pallet_not_found, no_path, bad_input, rate_limited, idle_timeout
}

}  // namespace

std::string FleetOutcome(const TruckView& truck) {
  if (!truck.cause.empty()) return OutcomeOfCause(truck.cause);
  if (truck.state == "docked") return "docked";
  if (truck.state == "aborted") return "aborted";
  // Dropped by the registry before an end of its own.
  if (truck.ended) return truck.dropped == SessionDrop::kReplaced ? "replaced" : "not_resumed";
  if (truck.parked) return "parked";
  return truck.state == "localizing" ? "localizing" : "docking";
}

bool IsEndOutcome(const std::string& outcome) {
  return outcome != "localizing" && outcome != "docking" && outcome != "parked";
}

}  // namespace palletdock::server
