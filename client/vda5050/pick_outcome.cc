#include "client/vda5050/pick_outcome.h"

namespace palletdock::vda5050 {
namespace {

// The localizer's own words for a result without a pallet.
std::string WhyNot(const v1::LocalizeResult& result) {
  if (result.has_best_rejected() && !result.best_rejected().reason().empty())
    return result.best_rejected().reason();
  return result.reason().empty() ? "no reason given" : result.reason();
}

}  // namespace

ActionOutcome LocalizationOutcome(const v1::LocalizeResult& result) {
  v1::LocalizeVerdict verdict = result.verdict_code();
  if (verdict == v1::LOCALIZE_VERDICT_UNSPECIFIED) {
    verdict = result.accepted() && result.pallets_size() > 0 ? v1::LOCALIZE_VERDICT_PICKABLE
              : result.has_best_rejected()                   ? v1::LOCALIZE_VERDICT_UNSPECIFIED
                                                             : v1::LOCALIZE_VERDICT_NOTHING_FOUND;
  }
  if (verdict != v1::LOCALIZE_VERDICT_BLOCKED && result.has_best_rejected() &&
      result.best_rejected().code() == v1::REJECTION_CODE_APPROACH_BLOCKED)
    verdict = v1::LOCALIZE_VERDICT_BLOCKED;
  if (verdict == v1::LOCALIZE_VERDICT_PICKABLE && result.pallets_size() > 0) return {true, "", ""};
  switch (verdict) {
    case v1::LOCALIZE_VERDICT_BLOCKED:
      return {false, "pallet blocked: " + WhyNot(result), "palletBlocked"};
    case v1::LOCALIZE_VERDICT_NO_ENTRY_IN_VIEW:
      return {false, "no entry face of the pallet in view: " + WhyNot(result),
              "palletEntryNotInView"};
    case v1::LOCALIZE_VERDICT_NOTHING_FOUND:
      return {false, "no pallet found: " + WhyNot(result), "palletNotFound"};
    default:
      return {false, "pallet not pickable: " + WhyNot(result), "palletNotFound"};
  }
}

ActionOutcome DockingEndOutcome(v1::DockState state, const std::string& reason) {
  if (state == v1::DOCK_STATE_DOCKED) return {true, reason.empty() ? "docked" : reason, ""};
  if (state == v1::DOCK_STATE_ABORTED)
    return {false, "docking aborted: " + (reason.empty() ? "no reason given" : reason),
            "dockingFailed"};
  return {false, "docking ended without docking" + (reason.empty() ? std::string() : ": " + reason),
          "dockingFailed"};
}

}  // namespace palletdock::vda5050
