#ifndef PALLETDOCK_SERVER_FLEET_PAGE_H_
#define PALLETDOCK_SERVER_FLEET_PAGE_H_

#include <prometheus/registry.h>

#include <chrono>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "server/fleet_snapshot.h"
#include "server/http_endpoint.h"
#include "server/session_registry.h"
#include "server/work_pool.h"

namespace palletdock::server {

// The live fleet page on the metrics listener (docs/operations.md "Fleet
// page"): GET / is a page (HTML, script and style built into the binary
// from server/fleet_page/, nothing fetched from elsewhere) that polls GET
// /fleet.json (docs/api.md "Fleet page JSON") once a second. Read only.
// Polling rather than server-sent events: the listener has two connection
// threads, and a page holding one open would leave Prometheus one.
class FleetPage {
 public:
  // All three must outlive the page.
  FleetPage(const SessionRegistry* sessions, const WorkPool* pool,
            std::shared_ptr<prometheus::Registry> metrics, std::string version);

  // Registers /, /fleet.js, /fleet.css and /fleet.json on `http`.
  void AddTo(HttpEndpoint* http);

  // What /fleet.json reports now.
  FleetSnapshot Snapshot();

  // /fleet.json's body: at most kJsonMaxAge old, so that any number of open
  // pages cost at most a few snapshots a second.
  std::string Json();
  static constexpr std::chrono::milliseconds kJsonMaxAge{500};

 private:
  struct CounterSample {
    std::chrono::steady_clock::time_point time;
    std::map<std::string, double> requests;  // by rpc
    double stream_messages = 0.0;
    double rejected = 0.0;
  };

  const SessionRegistry* const sessions_;
  const WorkPool* const pool_;
  const std::shared_ptr<prometheus::Registry> metrics_;
  const std::string version_;
  std::mutex mutex_;
  // Counter totals, at most one per second, kept for the rates' window.
  std::deque<CounterSample> samples_;
  std::mutex json_mutex_;  // held while a snapshot is made: callers wait for it
  std::string json_;
  std::chrono::steady_clock::time_point json_time_;
};

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_FLEET_PAGE_H_
