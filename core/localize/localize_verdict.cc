#include "core/localize/localize_verdict.h"

namespace palletdock {

std::string_view LocalizeVerdictName(LocalizeVerdict verdict) {
  switch (verdict) {
    case LocalizeVerdict::kNothingFound:
      return "nothing_found";
    case LocalizeVerdict::kPickable:
      return "pickable";
    case LocalizeVerdict::kBlocked:
      return "blocked";
    case LocalizeVerdict::kNoEntryInView:
      return "no_entry_in_view";
  }
  return "nothing_found";
}

std::string_view RejectionCodeName(RejectionCode code) {
  switch (code) {
    case RejectionCode::kNone:
      return "none";
    case RejectionCode::kNoCandidate:
      return "no_candidate";
    case RejectionCode::kTooFewPoints:
      return "too_few_points";
    case RejectionCode::kEntryFaceNotInView:
      return "entry_face_not_in_view";
    case RejectionCode::kEntryFaceOutOfView:
      return "entry_face_out_of_view";
    case RejectionCode::kEntryFaceHidden:
      return "entry_face_hidden";
    case RejectionCode::kEntryBlockUnmatched:
      return "entry_block_unmatched";
    case RejectionCode::kNothingBehindFront:
      return "nothing_behind_front";
    case RejectionCode::kRowMissing:
      return "row_missing";
    case RejectionCode::kTooFewBlocks:
      return "too_few_blocks";
    case RejectionCode::kTooFewVisiblePoints:
      return "too_few_visible_points";
    case RejectionCode::kLowMatchRatio:
      return "low_match_ratio";
    case RejectionCode::kSeeThrough:
      return "see_through";
    case RejectionCode::kApproachBlocked:
      return "approach_blocked";
    case RejectionCode::kOutsideSearchWindow:
      return "outside_search_window";
    case RejectionCode::kDegenerateFit:
      return "degenerate_fit";
    case RejectionCode::kSystematicMisfit:
      return "systematic_misfit";
  }
  return "none";
}

LocalizeVerdict VerdictOfRejection(RejectionCode code) {
  switch (code) {
    case RejectionCode::kNone:
      return LocalizeVerdict::kPickable;
    case RejectionCode::kApproachBlocked:
      return LocalizeVerdict::kBlocked;
    case RejectionCode::kEntryFaceNotInView:
    case RejectionCode::kEntryFaceOutOfView:
    case RejectionCode::kEntryFaceHidden:
      return LocalizeVerdict::kNoEntryInView;
    default:
      return LocalizeVerdict::kNothingFound;
  }
}

}  // namespace palletdock
