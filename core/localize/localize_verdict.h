#ifndef PALLETDOCK_CORE_LOCALIZE_LOCALIZE_VERDICT_H_
#define PALLETDOCK_CORE_LOCALIZE_LOCALIZE_VERDICT_H_

#include <string_view>

namespace palletdock {

// What a localization says a warehouse system may do (docs/formats.md
// "Localize result"): a WMS must tell "blocked" from "no pallet".
enum class LocalizeVerdict {
  kNothingFound,   // no pallet: nothing the acceptance test takes for one
  kPickable,       // a pallet whose entry face is in view and free to enter
  kBlocked,        // a pallet, but something stands in the corridor the truck needs
  kNoEntryInView,  // a pallet, but none of its entry faces is in view
};

// "nothing_found", "pickable", "blocked", "no_entry_in_view".
std::string_view LocalizeVerdictName(LocalizeVerdict verdict);

// Why the acceptance test or the localizer turned a candidate down. The
// message says it in words, with the numbers; code paths switch on this.
enum class RejectionCode {
  kNone,                 // accepted
  kNoCandidate,          // no candidate pose came out of the search
  kTooFewPoints,         // too few scan points in the search region
  kEntryFaceNotInView,   // the face would be seen too obliquely, or from behind
  kEntryFaceOutOfView,   // a block of the entry face lies outside the field of view
  kEntryFaceHidden,      // a block of the entry face is hidden behind nearer returns
  kEntryBlockUnmatched,  // a block of the entry face is in view but matched nothing
  kNothingBehindFront,   // a row of blocks with nothing behind it
  kRowMissing,           // a block row in view matched nothing
  kTooFewBlocks,         // too few of the model's blocks matched
  kTooFewVisiblePoints,  // too little of the model would be visible
  kLowMatchRatio,        // too few predicted returns found
  kSeeThrough,           // beams pass where the model has a block
  kApproachBlocked,      // something stands in the approach corridor
  kOutsideSearchWindow,  // the best fit lies outside the prior's window
  kDegenerateFit,        // the fit does not determine the pose
  kSystematicMisfit,     // residuals far above the sensor model
};

// What stands in a blocked pallet's approach corridor, in its entry frame.
struct ApproachObstruction {
  double distance = 0.0;  // from the entry face out to its nearest point, metres
  double width = 0.0;     // its extent across the beams, metres
  double lateral = 0.0;   // its centre's offset across the corridor (entry frame y), metres
};

// "no_candidate", "too_few_points", ...: the code's stable name.
std::string_view RejectionCodeName(RejectionCode code);

// A pallet is there when a candidate passed every test of its shape and
// failed only one of entering it.
LocalizeVerdict VerdictOfRejection(RejectionCode code);

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_LOCALIZE_LOCALIZE_VERDICT_H_
