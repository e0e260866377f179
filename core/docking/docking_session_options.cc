#include "core/docking/docking_session_options.h"

#include <cmath>

#include "core/common/option_checks.h"
#include "core/common/option_range.h"

namespace palletdock {

// Messages name the server's config keys (docking.*, planner.*): the
// options are set from there (docs/operations.md).
bool DockingSessionOptions::IsValid(std::string* error) const {
  if (!CheckOptionRange("docking.initial_scans", initial_scans, kInitialScansRange, error) ||
      !CheckOptionRange("docking.max_localize_attempts", max_localize_attempts,
                        kMaxLocalizeAttemptsRange, error) ||
      !CheckOptionRange("docking.relocalize_period", relocalize_period, kRelocalizePeriodRange,
                        error) ||
      !CheckOptionRange("docking.near_relocalize_period", near_relocalize_period,
                        kNearRelocalizePeriodRange, error) ||
      !CheckOptionRange("docking.near_distance", near_distance, kNearDistanceRange, error))
    return false;
  if (!CheckOptionRange("docking.near_max_fix_age", near_max_fix_age, OptionRange::Above(0, "s"),
                        error) ||
      !CheckOptionRange("docking.stopping_lag", controller.stopping_lead_time, kStoppingLagRange,
                        error) ||
      !CheckOptionRange("docking.fix_gain", fusion.position_gain,
                        OdometryFusionOptions::kPositionGainRange, error) ||
      !CheckOptionRange("docking.heading_fix_gain", fusion.heading_gain,
                        OdometryFusionOptions::kHeadingGainRange, error) ||
      !CheckOptionRange("docking.drift_gain", fusion.drift_gain,
                        OdometryFusionOptions::kDriftGainRange, error))
    return false;
  if (!(fusion.drift_gain < fusion.heading_gain))
    return OptionError(error, "docking.drift_gain: must be in [0, docking.heading_fix_gain)");
  // The fusion's other options, which no config key sets, as
  // "docking.fusion.max_position_jump".
  std::string sub;
  if (!fusion.IsValid(&sub)) return OptionError(error, "docking." + sub);
  if (!goal.IsValid(&sub)) return OptionError(error, "docking.goal: " + sub);
  if (!planner.IsValid(&sub)) return OptionError(error, "planner: " + sub);
  if (!controller.IsValid(&sub)) return OptionError(error, "docking." + sub);
  return true;
}

}  // namespace palletdock
