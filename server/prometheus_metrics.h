#ifndef PALLETDOCK_SERVER_PROMETHEUS_METRICS_H_
#define PALLETDOCK_SERVER_PROMETHEUS_METRICS_H_

#include <prometheus/counter.h>
#include <prometheus/family.h>
#include <prometheus/gauge.h>
#include <prometheus/histogram.h>
#include <prometheus/registry.h>

#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "server/metrics_sink.h"

namespace palletdock::server {

// The MetricsSink of palletdockd: every metric the server and the code it
// calls report, registered up front with its help text and buckets, in one
// prometheus-cpp registry that the /metrics exposer serves. Names that are
// not registered are ignored (and counted in
// palletdock_metrics_unknown_total) rather than invented at run time.
class PrometheusMetrics : public MetricsSink {
 public:
  // `version` goes into palletdock_build_info.
  explicit PrometheusMetrics(const std::string& version);

  void Increment(const std::string& name, const MetricLabels& labels, double value) override;
  void AddToGauge(const std::string& name, const MetricLabels& labels, double delta) override;
  void Observe(const std::string& name, const MetricLabels& labels, double value) override;

  // For the exposer.
  std::shared_ptr<prometheus::Registry> registry() const { return registry_; }

 private:
  struct HistogramFamily {
    prometheus::Family<prometheus::Histogram>* family = nullptr;
    prometheus::Histogram::BucketBoundaries buckets;
  };

  // The series that exist before anything is reported: build info, and the
  // unlabelled gauges and counters, so a dashboard sees 0, not "no data".
  void AddInitialSeries(const std::string& version);

  std::shared_ptr<prometheus::Registry> registry_;
  // Filled in the constructor and only read afterwards, so lookups need no lock
  // (the families lock themselves).
  std::unordered_map<std::string, prometheus::Family<prometheus::Counter>*> counters_;
  std::unordered_map<std::string, prometheus::Family<prometheus::Gauge>*> gauges_;
  std::unordered_map<std::string, HistogramFamily> histograms_;
  prometheus::Counter* unknown_ = nullptr;
};

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_PROMETHEUS_METRICS_H_
