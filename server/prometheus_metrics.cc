#include "server/prometheus_metrics.h"

#include <cmath>

namespace palletdock::server {
namespace {

prometheus::Labels ToLabels(const MetricLabels& labels) {
  return prometheus::Labels(labels.begin(), labels.end());
}

// `count` boundaries from `start`, each `factor` times the previous.
std::vector<double> Exponential(double start, double factor, int count) {
  std::vector<double> bounds;
  for (int i = 0; i < count; ++i) bounds.push_back(start * std::pow(factor, i));
  return bounds;
}

}  // namespace

PrometheusMetrics::PrometheusMetrics(const std::string& version)
    : registry_(std::make_shared<prometheus::Registry>()) {
  auto counter = [&](const char* name, const char* help) {
    counters_[name] = &prometheus::BuildCounter().Name(name).Help(help).Register(*registry_);
  };
  auto gauge = [&](const char* name, const char* help) {
    gauges_[name] = &prometheus::BuildGauge().Name(name).Help(help).Register(*registry_);
  };
  auto histogram = [&](const char* name, const char* help, std::vector<double> buckets) {
    histograms_[name] = {&prometheus::BuildHistogram().Name(name).Help(help).Register(*registry_),
                         std::move(buckets)};
  };
  // 0.5 ms to ~16 s: a control cycle is sub-millisecond, a detection seconds.
  const std::vector<double> latency = Exponential(0.0005, 2.0, 16);

  counter("palletdock_requests_total", "RPCs finished, by rpc and gRPC status code.");
  histogram("palletdock_request_duration_seconds",
            "Time from receiving a unary RPC to answering it, by rpc.", latency);
  counter("palletdock_localizations_total",
          "Localizations run, by outcome (accepted, rejected, error, cancelled) and model.");
  histogram("palletdock_localization_duration_seconds", "Time inside the localizer.", latency);
  histogram("palletdock_localization_match_ratio",
            "Acceptance-test match ratio of the best accepted pallet.",
            {0.5, 0.6, 0.7, 0.8, 0.85, 0.9, 0.95, 0.98, 1.0});
  histogram("palletdock_localization_energy_evaluations",
            "Energy evaluations per localization (search effort).", Exponential(1000, 2.0, 12));
  histogram("palletdock_localization_generations",
            "Genetic-search generations per localization (search effort).",
            {10, 20, 40, 60, 80, 120, 160, 240});
  counter("palletdock_vision_localizations_total",
          "Localizations given an image, by outcome: applied (the fit used the colour "
          "filter's returns) or fallback (answered by LIDAR alone: the filtered search "
          "failed or the filter removed most returns).");
  counter("palletdock_plans_total", "Paths planned, by outcome (planned, infeasible, error).");
  gauge("palletdock_dock_streams_active", "Dock streams open now.");
  gauge("palletdock_trucks_active", "Trucks with a docking session now.");
  counter("palletdock_stream_messages_received_total",
          "Dock stream messages received, by kind (start, scan, odometry, cancel).");
  counter("palletdock_stream_messages_sent_total",
          "Dock stream messages sent, by kind (state, localization, path, command).");
  counter("palletdock_dockings_total", "Dock streams ended, by final state and reason class.");
  histogram("palletdock_control_cycle_seconds",
            "Time from receiving an odometry update to sending its command.",
            Exponential(0.00005, 2.0, 14));
  gauge("palletdock_work_queue_depth", "Tasks waiting for a worker.");
  gauge("palletdock_work_busy_workers", "Workers running a task.");
  counter("palletdock_work_rejected_total",
          "Tasks refused because the work queue was full (answered RESOURCE_EXHAUSTED).");
  gauge("palletdock_work_expensive_queue_depth",
        "Expensive tasks waiting for the expensive lane (see expensive_lane.work_units).");
  gauge("palletdock_work_expensive_busy", "Expensive lane threads running a task.");
  counter("palletdock_work_expensive_total",
          "Tasks sent to the expensive lane (accepted; refused ones count as rejected).");
  counter("palletdock_rate_limited_total",
          "Calls and Dock streams refused by a per-truck rate limit (RESOURCE_EXHAUSTED), by "
          "rpc and limit (requests, stream_messages).");
  counter("palletdock_malformed_requests_total",
          "Calls whose request bytes were not their message (answered INVALID_ARGUMENT), by rpc.");
  counter("palletdock_images_dropped_total",
          "Dock stream images not kept, by reason (memory: limits.max_image_memory_bytes "
          "reached).");
  gauge("palletdock_dock_image_bytes",
        "Bytes of decoded Dock stream images held now, all streams (at most "
        "limits.max_image_memory_bytes; a parked session holds none).");
  gauge("palletdock_distance_field_cache_bytes",
        "Bytes of model distance fields kept for reuse (limits.distance_field_cache_bytes).");
  gauge("palletdock_build_info", "Always 1; the labels say which build runs.");
  counter("palletdock_metrics_unknown_total",
          "Reports under a metric name this server does not register (a bug).");

  AddInitialSeries(version);
}

void PrometheusMetrics::AddInitialSeries(const std::string& version) {
  gauges_["palletdock_build_info"]->Add({{"version", version}}).Set(1.0);
  for (const char* name : {"palletdock_dock_streams_active", "palletdock_trucks_active",
                           "palletdock_distance_field_cache_bytes", "palletdock_work_queue_depth",
                           "palletdock_work_busy_workers", "palletdock_work_expensive_queue_depth",
                           "palletdock_dock_image_bytes", "palletdock_work_expensive_busy"})
    gauges_[name]->Add({});
  counters_["palletdock_work_rejected_total"]->Add({});
  counters_["palletdock_work_expensive_total"]->Add({});
  unknown_ = &counters_["palletdock_metrics_unknown_total"]->Add({});
}

void PrometheusMetrics::Increment(const std::string& name, const MetricLabels& labels,
                                  double value) {
  const auto it = counters_.find(name);
  if (it == counters_.end()) {
    unknown_->Increment();
    return;
  }
  it->second->Add(ToLabels(labels)).Increment(value);
}

void PrometheusMetrics::AddToGauge(const std::string& name, const MetricLabels& labels,
                                   double delta) {
  const auto it = gauges_.find(name);
  if (it == gauges_.end()) {
    unknown_->Increment();
    return;
  }
  it->second->Add(ToLabels(labels)).Increment(delta);
}

void PrometheusMetrics::Observe(const std::string& name, const MetricLabels& labels, double value) {
  const auto it = histograms_.find(name);
  if (it == histograms_.end()) {
    unknown_->Increment();
    return;
  }
  it->second.family->Add(ToLabels(labels), it->second.buckets).Observe(value);
}

}  // namespace palletdock::server
