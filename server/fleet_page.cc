#include "server/fleet_page.h"

#include <algorithm>
#include <utility>
#include <vector>

#include "server/fleet_page_assets.h"  // generated from server/fleet_page/

namespace palletdock::server {
namespace {

// Rates are over about this long: short enough to follow a change of load
// within seconds, long enough to smooth the bursts of 50 Hz streams.
constexpr auto kRateWindow = std::chrono::seconds(10);
constexpr auto kSampleInterval = std::chrono::seconds(1);

HttpEndpoint::Page Asset(const char* content_type, const char* body) {
  return [content_type, body](const HttpRequest&) {
    HttpResponse response;
    response.content_type = content_type;
    response.body = body;
    return response;
  };
}

void Label(const prometheus::ClientMetric& m, const std::string& name, std::string* value) {
  for (const prometheus::ClientMetric::Label& l : m.label)
    if (l.name == name) *value = l.value;
}

}  // namespace

FleetPage::FleetPage(const SessionRegistry* sessions, const WorkPool* pool,
                     std::shared_ptr<prometheus::Registry> metrics, std::string version)
    : sessions_(sessions),
      pool_(pool),
      metrics_(std::move(metrics)),
      version_(std::move(version)) {}

void FleetPage::AddTo(HttpEndpoint* http) {
  http->AddPage("/", Asset("text/html; charset=utf-8", kFleetIndexHtml));
  http->AddPage("/fleet.js", Asset("text/javascript; charset=utf-8", kFleetJs));
  http->AddPage("/fleet.css", Asset("text/css; charset=utf-8", kFleetCss));
  http->AddPage("/fleet.json", [this](const HttpRequest&) {
    HttpResponse response;
    response.content_type = "application/json";
    response.body = Json();
    return response;
  });
}

std::string FleetPage::Json() {
  std::lock_guard<std::mutex> lock(json_mutex_);
  const auto now = std::chrono::steady_clock::now();
  if (json_.empty() || now - json_time_ >= kJsonMaxAge) {
    json_ = FleetJson(Snapshot());
    json_time_ = now;
  }
  return json_;
}

FleetSnapshot FleetPage::Snapshot() {
  FleetSnapshot snapshot;
  snapshot.now = WallSeconds();
  snapshot.version = version_;
  for (const std::shared_ptr<const SessionTrace>& trace : sessions_->Traces())
    snapshot.trucks.push_back(trace->View());
  // Live trucks by id, then the ended ones as the registry lists them (newest first).
  std::stable_sort(snapshot.trucks.begin(), snapshot.trucks.end(),
                   [](const TruckView& a, const TruckView& b) {
                     if (a.ended != b.ended) return !a.ended;
                     return !a.ended && a.truck_id < b.truck_id;
                   });
  snapshot.work.workers = pool_->threads();
  snapshot.work.capacity = pool_->capacity();

  CounterSample sample;
  sample.time = std::chrono::steady_clock::now();
  for (const prometheus::MetricFamily& family : metrics_->Collect()) {
    for (const prometheus::ClientMetric& m : family.metric) {
      if (family.name == "palletdock_work_queue_depth") snapshot.work.queued = m.gauge.value;
      if (family.name == "palletdock_work_busy_workers") snapshot.work.busy = m.gauge.value;
      if (family.name == "palletdock_stream_messages_received_total")
        sample.stream_messages += m.counter.value;
      if (family.name == "palletdock_work_rejected_total") sample.rejected += m.counter.value;
      if (family.name == "palletdock_dockings_total") {
        std::string state;
        Label(m, "state", &state);
        if (state == "docked") snapshot.dockings.docked += m.counter.value;
        if (state == "aborted") snapshot.dockings.aborted += m.counter.value;
      }
      if (family.name == "palletdock_requests_total") {
        std::string rpc;
        Label(m, "rpc", &rpc);
        sample.requests[rpc] += m.counter.value;
      }
    }
  }
  std::lock_guard<std::mutex> lock(mutex_);
  // Samples are taken only when the page is asked for, so after a quiet
  // spell the oldest one may be far older than the window: those go, and
  // the rates then start anew (window 0), never spanning more than
  // kRateWindow (docs/api.md).
  while (!samples_.empty() && sample.time - samples_.front().time > kRateWindow)
    samples_.pop_front();
  if (samples_.empty() || sample.time - samples_.back().time >= kSampleInterval)
    samples_.push_back(sample);
  const CounterSample& first = samples_.front();
  const double window = std::chrono::duration<double>(sample.time - first.time).count();
  if (window > 0.0) {
    snapshot.rates.window = window;
    for (const auto& [rpc, total] : sample.requests) {
      auto before = first.requests.find(rpc);
      snapshot.rates.requests[rpc] =
          (total - (before == first.requests.end() ? 0.0 : before->second)) / window;
    }
    snapshot.rates.stream_messages = (sample.stream_messages - first.stream_messages) / window;
    snapshot.rates.rejected = (sample.rejected - first.rejected) / window;
  }
  return snapshot;
}

}  // namespace palletdock::server
