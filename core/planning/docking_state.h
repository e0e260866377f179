#ifndef PALLETDOCK_CORE_PLANNING_DOCKING_STATE_H_
#define PALLETDOCK_CORE_PLANNING_DOCKING_STATE_H_

namespace palletdock {

// Where a docking is (docs/api.md's Dock protocol): localizing the pallet
// from the standing truck, following the planned path, on the straight final
// approach, and its two ends. The PC-Sliding controller runs from following
// on; the docking session adds localizing before it. One enum for both, so
// that no layer translates states or names them twice.
enum class DockingState { kLocalizing, kFollowing, kFinalApproach, kDocked, kAborted };

// "localizing", "following", "final_approach", "docked", "aborted": the names
// of logs, metrics labels, the fleet page and the command line.
const char* DockingStateName(DockingState state);

inline bool IsFinal(DockingState state) {
  return state == DockingState::kDocked || state == DockingState::kAborted;
}

// Why a docking ended, as a code that clients, metrics and the fleet page
// switch on (the reason beside it is text for people, never parsed).
enum class DockEndCause {
  kNone,  // not ended
  kDocked,
  // The first localization found no pallet, max_localize_attempts times.
  kPalletNotFound,
  // No docking goal or no path to it from the estimate, or no controller
  // for the path (bad options).
  kNoPath,
  // The controller gave up: timeout, a tracking error beyond its limits,
  // re-plans failing cycle after cycle, a non-finite estimate.
  kTimeout,
  kTrackingError,
  kReplanFailed,
  kInvalidEstimate,
  // Ended from outside: the truck cancelled, closed its side of the stream,
  // sent bad input or too much; nothing came for the idle timeout.
  kCancelledByTruck,
  kStreamEnded,
  kBadInput,
  kRateLimited,
  kIdleTimeout,
};

// "docked", "pallet_not_found", "no_path", "timeout", "tracking_error",
// "replan_failed", "invalid_estimate", "cancelled", "stream_ended",
// "bad_input", "rate_limited", "idle_timeout"; "" for kNone.
const char* DockEndCauseName(DockEndCause cause);

// Ended from outside the docking (the truck, the stream, the server's
// limits) rather than by the docking itself.
bool IsCancellation(DockEndCause cause);

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_PLANNING_DOCKING_STATE_H_
