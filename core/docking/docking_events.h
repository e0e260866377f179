#ifndef PALLETDOCK_CORE_DOCKING_DOCKING_EVENTS_H_
#define PALLETDOCK_CORE_DOCKING_DOCKING_EVENTS_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <variant>

#include "core/common/status.h"
#include "core/geometry/pose2d.h"
#include "core/localize/localizer.h"
#include "core/planning/docking_state.h"
#include "core/planning/path.h"
#include "core/planning/posture.h"
#include "core/planning/velocity_profile.h"

namespace palletdock {

// The session entered `state` (or, on a resume, repeats it).
struct DockingStateChange {
  DockingState state = DockingState::kLocalizing;
  // Set when the docking ended (docked or aborted): why, as a code.
  DockEndCause cause = DockEndCause::kNone;
  // For people: the end's details ("pallet not found after 3 localizations:
  // ..."), "resumed" on a resume; never parsed.
  std::string reason;
  double stamp = 0.0;  // odometry clock
};

// A localization the session ran and what it made of it.
struct DockingLocalization {
  bool initial = false;  // the first fit (the path is planned on it)
  double scan_stamp = 0.0;
  // The localizer's answer, or why there is none (a failed vision filter).
  StatusOr<LocalizeResult> result = Status::Internal("not run");
  // The pallet where the session now believes it (odometry frame), once known.
  std::optional<Pose2d> pallet_in_odometry;
  // Whether it changed the estimate (a fix far from the prediction is taken
  // as a wrong match and ignored).
  bool applied = false;
};

// A planned docking path: from the estimate to the pallet's entry posture,
// with the speeds the controller will command.
struct DockingPath {
  std::uint64_t id = 0;  // never 0: commands name it
  Path path;
  Posture goal;  // the fork-entry posture
  VelocityProfile profile;
};

// The session planned a path (or, on resume, repeats the current one).
struct DockingPathAnnouncement {
  std::shared_ptr<const DockingPath> path;
};

// The answer to one odometry update.
struct DockingCommand {
  std::uint64_t sequence = 0;  // the odometry update's
  double stamp = 0.0;
  Posture estimate;  // the fused pose the command was computed from
  // Zero while localizing and after the end.
  double curvature = 0.0;  // 1/m
  double speed = 0.0;      // m/s
  double lateral_error = 0.0;
  double heading_error = 0.0;
  double remaining = 0.0;  // m of path left
  DockingState state = DockingState::kLocalizing;
  std::uint64_t path_id = 0;  // 0 while there is no path
};

// What a session says, in order; the server writes each as one DockResponse.
using DockingEvent =
    std::variant<DockingStateChange, DockingLocalization, DockingPathAnnouncement, DockingCommand>;

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_DOCKING_DOCKING_EVENTS_H_
