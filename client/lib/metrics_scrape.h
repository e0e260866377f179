#ifndef PALLETDOCK_CLIENT_LIB_METRICS_SCRAPE_H_
#define PALLETDOCK_CLIENT_LIB_METRICS_SCRAPE_H_

#include <string>
#include <vector>

namespace palletdock::client {

// GETs http://HOST:PORT/metrics (palletdockd --metrics) into `text`, the
// Prometheus text, waiting at most `timeout_seconds` for each step. False
// with `error` naming the address and what failed (no connection, not HTTP
// 200, ...).
bool ScrapeMetrics(const std::string& host_port, std::string* text, std::string* error,
                   double timeout_seconds = 5.0);

// The sum of the samples of `metric` in Prometheus text whose label set
// contains every one of `labels` (each written as name="value"); 0 when
// there is none. Sums over the other labels, e.g. every code of an rpc.
double MetricSum(const std::string& text, const std::string& metric,
                 const std::vector<std::string>& labels = {});

}  // namespace palletdock::client

#endif  // PALLETDOCK_CLIENT_LIB_METRICS_SCRAPE_H_
