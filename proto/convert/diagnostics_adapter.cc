#include "proto/convert/diagnostics_adapter.h"

namespace palletdock {

v1::LocalizeDiagnostics DiagnosticsToProto(const LocalizeDiagnostics& diagnostics) {
  v1::LocalizeDiagnostics d;
  d.set_beams(diagnostics.beams);
  d.set_scans(diagnostics.scans);
  d.set_points(diagnostics.points);
  d.set_points_removed_by_filter(diagnostics.points_removed_by_filter);
  d.set_points_in_region(diagnostics.points_in_region);
  d.set_attempts(diagnostics.attempts);
  d.set_generations(diagnostics.generations);
  d.set_energy_evaluations(diagnostics.energy_evaluations);
  d.set_candidates_tested(diagnostics.candidates_tested);
  d.set_localize_seconds(diagnostics.elapsed_seconds);
  d.set_vision(FilterUseName(diagnostics.filter_use));
  d.set_vision_fallback_reason(diagnostics.filter_fallback_reason);
  return d;
}

}  // namespace palletdock
