#include "core/docking/docking_session_options.h"

#include <cmath>

#include "core/common/option_checks.h"

namespace palletdock {

// Messages name the server's config keys (docking.*, planner.*): the
// options are set from there (docs/operations.md).
bool DockingSessionOptions::IsValid(std::string* error) const {
  if (initial_scans < 1 || initial_scans > 100)
    return OptionError(error, "docking.initial_scans: must be in [1, 100]");
  if (max_localize_attempts < 1)
    return OptionError(error, "docking.max_localize_attempts: must be >= 1");
  if (!(std::isfinite(relocalize_period) && relocalize_period >= 0.0))
    return OptionError(error, "docking.relocalize_period: must be >= 0 seconds");
  if (!(std::isfinite(near_relocalize_period) && near_relocalize_period >= 0.0))
    return OptionError(error, "docking.near_relocalize_period: must be >= 0 seconds");
  if (!(std::isfinite(near_distance) && near_distance >= 0.0))
    return OptionError(error, "docking.near_distance: must be >= 0 m");
  if (!IsPositiveFinite(near_max_fix_age))
    return OptionError(error, "docking.near_max_fix_age: must be positive");
  if (!(std::isfinite(controller.stopping_lead_time) && controller.stopping_lead_time >= 0.0 &&
        controller.stopping_lead_time <= 2.0))
    return OptionError(error, "docking.stopping_lag: must be in [0, 2] seconds");
  if (!(fusion.position_gain > 0.0 && fusion.position_gain <= 1.0))
    return OptionError(error, "docking.fix_gain: must be in (0, 1]");
  if (!(fusion.heading_gain > 0.0 && fusion.heading_gain <= 1.0))
    return OptionError(error, "docking.heading_fix_gain: must be in (0, 1]");
  if (!(fusion.drift_gain >= 0.0 && fusion.drift_gain < fusion.heading_gain))
    return OptionError(error, "docking.drift_gain: must be in [0, docking.heading_fix_gain)");
  if (!IsPositiveFinite(fusion.max_position_jump))
    return OptionError(error, "docking.max_fix_position_jump: must be positive");
  if (!IsPositiveFinite(fusion.max_heading_jump))
    return OptionError(error, "docking.max_fix_heading_jump: must be positive");
  std::string sub;
  if (!fusion.IsValid(&sub)) return OptionError(error, "docking." + sub);
  if (!goal.IsValid(&sub)) return OptionError(error, "docking.goal: " + sub);
  if (!planner.IsValid(&sub)) return OptionError(error, "planner: " + sub);
  if (!controller.IsValid(&sub)) return OptionError(error, "docking." + sub);
  return true;
}

}  // namespace palletdock
