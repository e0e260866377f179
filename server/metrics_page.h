#ifndef PALLETDOCK_SERVER_METRICS_PAGE_H_
#define PALLETDOCK_SERVER_METRICS_PAGE_H_

#include <prometheus/collectable.h>

#include <memory>
#include <vector>

#include "server/http_endpoint.h"

namespace palletdock::server {

// GET /metrics: the Prometheus text format of `collectables`, collected at
// each request.
HttpEndpoint::Page MetricsPage(std::vector<std::shared_ptr<prometheus::Collectable>> collectables);

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_METRICS_PAGE_H_
