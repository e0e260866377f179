#include "server/fleet_outcome.h"

#include <utility>
#include <vector>

namespace palletdock::server {
namespace {

bool StartsWith(const std::string& text, const std::string& prefix) {
  return text.rfind(prefix, 0) == 0;
}

// The abort reasons core/docking/docking_session.cc writes (its SetState
// and Cancel calls) and the cancel reasons server/dock_handler.cc gives,
// most specific first.
const std::vector<std::pair<const char*, const char*>>& AbortPrefixes() {
  static const std::vector<std::pair<const char*, const char*>> kPrefixes = {
      {"pallet not found", "pallet_not_found"},
      {"docking goal:", "no_docking_goal"},
      {"no path to the pallet", "no_path"},
      {"controller:", "controller_failed"},
      {"cancelled: idle timeout", "idle_timeout"},
      {"cancelled: rate limited", "rate_limited"},
      {"cancelled: bad input", "bad_input"},
      {"cancelled: stream ended by the truck", "stream_closed"},
      {"cancelled: stream ended", "stream_closed"},
      {"cancelled:", "cancelled_by_truck"},
  };
  return kPrefixes;
}

}  // namespace

std::string FleetOutcome(const TruckView& truck) {
  if (truck.state == "docked") return "docked";
  if (truck.state == "aborted") {
    for (const auto& [prefix, code] : AbortPrefixes())
      if (StartsWith(truck.reason, prefix)) return code;
    return "aborted";
  }
  // Dropped by the registry before an end of its own.
  if (truck.ended) {
    if (StartsWith(truck.ended_why, "the truck started")) return "replaced";
    return "not_resumed";
  }
  if (truck.parked) return "parked";
  return truck.state == "localizing" ? "localizing" : "docking";
}

bool IsEndOutcome(const std::string& outcome) {
  return outcome != "localizing" && outcome != "docking" && outcome != "parked";
}

}  // namespace palletdock::server
