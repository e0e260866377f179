#ifndef PALLETDOCK_SERVER_METRICS_SINK_H_
#define PALLETDOCK_SERVER_METRICS_SINK_H_

#include <map>
#include <string>

namespace palletdock {

// Label names to values. Keep label values low-cardinality (rpc, outcome,
// model), never a request or truck id: each distinct set is a time series.
using MetricLabels = std::map<std::string, std::string>;

// Where the handlers, the work pool and the session registry report what
// they did, without knowing the metrics system (prometheus_metrics.h
// implements it; tests record into their own). Core reports nothing: it
// returns diagnostics, which the server turns into metrics. Names follow
// Prometheus conventions (palletdock_ prefix, base units, _total counters,
// _seconds histograms); an implementation may ignore names it does not know.
// Implementations must be thread-safe.
class MetricsSink {
 public:
  virtual ~MetricsSink() = default;

  // Adds `value` (>= 0) to a counter.
  virtual void Increment(const std::string& name, const MetricLabels& labels,
                         double value = 1.0) = 0;

  // Adds `delta` (any sign) to a gauge.
  virtual void AddToGauge(const std::string& name, const MetricLabels& labels, double delta) = 0;

  // Records one observation in a histogram.
  virtual void Observe(const std::string& name, const MetricLabels& labels, double value) = 0;
};

// Discards everything: for callers that do not export metrics (palletctl
// --local, tests).
class NullMetricsSink : public MetricsSink {
 public:
  void Increment(const std::string&, const MetricLabels&, double) override {}
  void AddToGauge(const std::string&, const MetricLabels&, double) override {}
  void Observe(const std::string&, const MetricLabels&, double) override {}
};

}  // namespace palletdock

#endif  // PALLETDOCK_SERVER_METRICS_SINK_H_
