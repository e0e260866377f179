#ifndef PALLETDOCK_SERVER_FLEET_SNAPSHOT_H_
#define PALLETDOCK_SERVER_FLEET_SNAPSHOT_H_

#include <map>
#include <string>
#include <vector>

#include "server/session_trace.h"

namespace palletdock::server {

// The work pool's load (its Prometheus gauges) and size.
struct WorkLoad {
  double queued = 0.0;  // tasks waiting for a worker
  double busy = 0.0;    // workers running a task
  int workers = 0;
  int capacity = 0;  // tasks that may wait
};

// Per-second rates over the last `window` seconds, from the server's counters.
struct RequestRates {
  double window = 0.0;                     // s; 0 until two samples exist
  std::map<std::string, double> requests;  // finished RPCs per s, by rpc
  double stream_messages = 0.0;            // Dock stream messages received per s
  double rejected = 0.0;                   // work refused (queue full) per s
};

// Dockings by how they stand: the live ones now, the ended ones since the
// server started (the palletdock_dockings_total counter).
struct DockingCounts {
  double docked = 0.0;
  double aborted = 0.0;
};

// Everything /fleet.json reports (docs/api.md "Fleet page JSON").
struct FleetSnapshot {
  double now = 0.0;  // s since the Unix epoch
  std::string version;
  std::vector<TruckView> trucks;  // live first (by truck id), then ended, newest first
  WorkLoad work;
  RequestRates rates;
  DockingCounts dockings;
};

// The snapshot as the JSON document of docs/api.md, events of all trucks
// merged (newest first, at most `max_events`).
std::string FleetJson(const FleetSnapshot& snapshot, size_t max_events = 50);

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_FLEET_SNAPSHOT_H_
