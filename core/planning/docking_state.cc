#include "core/planning/docking_state.h"

namespace palletdock {

const char* DockingStateName(DockingState state) {
  switch (state) {
    case DockingState::kLocalizing:
      return "localizing";
    case DockingState::kFollowing:
      return "following";
    case DockingState::kFinalApproach:
      return "final_approach";
    case DockingState::kDocked:
      return "docked";
    case DockingState::kAborted:
      return "aborted";
  }
  return "unknown";
}

const char* DockEndCauseName(DockEndCause cause) {
  switch (cause) {
    case DockEndCause::kNone:
      return "";
    case DockEndCause::kDocked:
      return "docked";
    case DockEndCause::kPalletNotFound:
      return "pallet_not_found";
    case DockEndCause::kNoPath:
      return "no_path";
    case DockEndCause::kTimeout:
      return "timeout";
    case DockEndCause::kTrackingError:
      return "tracking_error";
    case DockEndCause::kReplanFailed:
      return "replan_failed";
    case DockEndCause::kInvalidEstimate:
      return "invalid_estimate";
    case DockEndCause::kCancelledByTruck:
      return "cancelled";
    case DockEndCause::kStreamEnded:
      return "stream_ended";
    case DockEndCause::kBadInput:
      return "bad_input";
    case DockEndCause::kRateLimited:
      return "rate_limited";
    case DockEndCause::kIdleTimeout:
      return "idle_timeout";
  }
  return "unknown";
}

bool IsCancellation(DockEndCause cause) {
  switch (cause) {
    case DockEndCause::kCancelledByTruck:
    case DockEndCause::kStreamEnded:
    case DockEndCause::kBadInput:
    case DockEndCause::kRateLimited:
    case DockEndCause::kIdleTimeout:
      return true;
    default:
      return false;
  }
}

}  // namespace palletdock
