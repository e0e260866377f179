#ifndef PALLETDOCK_CLIENT_VDA5050_PICK_OUTCOME_H_
#define PALLETDOCK_CLIENT_VDA5050_PICK_OUTCOME_H_

#include <string>

#include "palletdock/v1/palletdock_service.pb.h"

namespace palletdock::vda5050 {

// How one step of a pick (or detectObject, finePositioning) ended, in VDA
// 5050 terms: FINISHED, or FAILED with a resultDescription for people and an
// entry for the state's `errors`.
struct ActionOutcome {
  bool ok = false;
  std::string result_description;
  // errorType of the state's error entry ("" when ok): palletNotFound,
  // palletBlocked, palletEntryNotInView, dockingFailed, palletdockError,
  // actionCancelled, vehicleError.
  std::string error_type;
};

// The one place where a localization's verdict becomes a VDA result, so that
// a localizer that tells more (verdicts, rejection codes) shows through
// unchanged everywhere: PICKABLE is ok; BLOCKED (or a rejection coded
// APPROACH_BLOCKED), NO_ENTRY_IN_VIEW and NOTHING_FOUND fail with their
// reason. An older server that sends no verdict is judged by `accepted`.
ActionOutcome LocalizationOutcome(const v1::LocalizeResult& result);

// The one place where the end of a Dock stream becomes a VDA result: DOCKED
// is ok, ABORTED (and a stream that ended without either) fails with the
// server's reason.
ActionOutcome DockingEndOutcome(v1::DockState state, const std::string& reason);

}  // namespace palletdock::vda5050

#endif  // PALLETDOCK_CLIENT_VDA5050_PICK_OUTCOME_H_
