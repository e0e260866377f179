#ifndef PALLETDOCK_SERVER_LOCALIZATION_METRICS_H_
#define PALLETDOCK_SERVER_LOCALIZATION_METRICS_H_

#include <string>

#include "core/common/status.h"
#include "core/localize/localizer.h"
#include "server/metrics_sink.h"

namespace palletdock::server {

// The value of the "model" metric label: a built-in model's name; client
// models share "model_definition", so that clients cannot grow the metrics
// without bound by sending new names.
std::string ModelLabel(const std::string& model_name, bool client_model);

// Reports one localization's outcome and search effort (Localize calls and
// the Dock streams' localizations alike).
void ReportLocalization(MetricsSink* metrics, const std::string& model,
                        const StatusOr<LocalizeResult>& result);

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_LOCALIZATION_METRICS_H_
