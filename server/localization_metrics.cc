#include "server/localization_metrics.h"

#include <atomic>
#include <cstdint>

#include "core/localize/distance_field_cache.h"

namespace palletdock::server {

std::string ModelLabel(const std::string& model_name, bool client_model) {
  return client_model ? "model_definition" : model_name;
}

void ReportLocalization(MetricsSink* metrics, const std::string& model,
                        const StatusOr<LocalizeResult>& result) {
  {
    // The gauge follows the process's one cache by differences: the
    // exchanged values telescope to the latest size whatever the order.
    static std::atomic<int64_t> reported{0};
    const auto now = static_cast<int64_t>(DistanceFieldCache::Shared().bytes());
    const int64_t before = reported.exchange(now);
    if (now != before)
      metrics->AddToGauge("palletdock_distance_field_cache_bytes", {},
                          static_cast<double>(now - before));
  }
  if (!result.ok()) {
    const bool cancelled = result.status().code() == StatusCode::kCancelled;
    metrics->Increment("palletdock_localizations_total",
                       {{"outcome", cancelled ? "cancelled" : "error"},
                        {"model", model},
                        {"verdict", "none"}});
    return;
  }
  const LocalizeDiagnostics& d = result->diagnostics;
  metrics->Increment("palletdock_localizations_total",
                     {{"outcome", result->accepted ? "accepted" : "rejected"},
                      {"model", model},
                      {"verdict", std::string(LocalizeVerdictName(result->verdict))}});
  metrics->Observe("palletdock_localization_duration_seconds", {}, d.elapsed_seconds);
  metrics->Observe("palletdock_localization_energy_evaluations", {},
                   static_cast<double>(d.energy_evaluations));
  metrics->Observe("palletdock_localization_generations", {}, d.generations);
  if (result->accepted && !result->pallets.empty())
    metrics->Observe("palletdock_localization_match_ratio", {},
                     result->pallets.front().match_ratio);
  if (d.filter_use != FilterUse::kOff)
    metrics->Increment("palletdock_vision_localizations_total",
                       {{"outcome", FilterUseName(d.filter_use)}});
}

}  // namespace palletdock::server
