#include "proto/convert/sim/docking_summary_adapter.h"

#include "proto/convert/path_adapter.h"

namespace palletdock {

v1::DockingSimulationSummary DockingSummaryToProto(const DockingSimulationResult& result,
                                                   const std::string& vehicle, uint64_t seed,
                                                   double sample_step) {
  v1::DockingSimulationSummary out;
  out.set_vehicle(vehicle);
  out.set_seed(seed);
  out.set_state(DockingStateName(result.final_state));
  out.set_reason(result.reason);
  out.set_cause(DockEndCauseName(result.cause));
  out.set_localizations(result.localizations);
  out.set_relocalizations_applied(result.relocalizations_applied);
  out.set_final_longitudinal_error(result.final_longitudinal_error);
  out.set_final_lateral_error(result.final_lateral_error);
  out.set_final_heading_error(result.final_heading_error);
  out.set_max_tracking_error(result.max_tracking_error);
  out.set_max_tracking_error_s(result.max_tracking_error_s);
  out.set_duration(result.duration);
  *out.mutable_plan() = PathToProto(result.plan, result.goal, sample_step);
  return out;
}

}  // namespace palletdock
