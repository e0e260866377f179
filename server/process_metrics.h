#ifndef PALLETDOCK_SERVER_PROCESS_METRICS_H_
#define PALLETDOCK_SERVER_PROCESS_METRICS_H_

#include <prometheus/collectable.h>
#include <prometheus/metric_family.h>

#include <vector>

namespace palletdock::server {

// The standard Prometheus process metrics (the names every exporter uses,
// so stock dashboards and alerts work): process_cpu_seconds_total,
// process_resident_memory_bytes, process_virtual_memory_bytes,
// process_open_fds, process_max_fds and process_start_time_seconds, read
// from the kernel at each scrape. prometheus-cpp has no such collector.
// CPU seconds per request (rate of process_cpu_seconds_total over rate of
// palletdock_requests_total) is what a server costs beside the work itself;
// `palletctl bench --metrics` reads it so.
class ProcessMetrics : public prometheus::Collectable {
 public:
  ProcessMetrics();
  std::vector<prometheus::MetricFamily> Collect() const override;

 private:
  double start_time_seconds_;
};

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_PROCESS_METRICS_H_
