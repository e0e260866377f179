#include "proto/convert/docking_adapter.h"

#include <utility>

#include "proto/convert/diagnostics_adapter.h"
#include "proto/convert/localize_adapter.h"
#include "proto/convert/path_adapter.h"
#include "proto/convert/pose_adapter.h"

namespace palletdock {
namespace {

constexpr double kPathSampleStep = 0.05;  // m

struct ToResponse {
  v1::DockResponse* response;

  void operator()(const DockingStateChange& change) const {
    v1::DockStateChange* out = response->mutable_state();
    out->set_state(DockStateToProto(change.state));
    out->set_cause(DockEndCauseToProto(change.cause));
    out->set_reason(change.reason);
    out->set_stamp(change.stamp);
  }

  void operator()(const DockingLocalization& localization) const {
    v1::DockLocalization* out = response->mutable_localization();
    out->set_initial(localization.initial);
    out->set_scan_stamp(localization.scan_stamp);
    const StatusOr<LocalizeResult>& result = localization.result;
    if (!result.ok()) {
      out->mutable_result()->set_accepted(false);
      out->mutable_result()->set_reason(result.status().message());
    } else {
      *out->mutable_result() = ResultToProto("", *result);
      out->mutable_result()->clear_file();
      *out->mutable_diagnostics() = DiagnosticsToProto(result->diagnostics);
    }
    if (localization.pallet_in_odometry)
      *out->mutable_pallet_in_odometry() = PoseToProto(*localization.pallet_in_odometry);
    out->set_applied(localization.applied);
  }

  void operator()(const DockingPathAnnouncement& announced) const {
    const DockingPath& path = *announced.path;
    *response->mutable_path() = PathToProto(path.path, path.goal, kPathSampleStep, &path.profile);
    response->set_path_id(path.id);
  }

  void operator()(const DockingCommand& command) const {
    v1::DockCommand* out = response->mutable_command();
    out->set_sequence(command.sequence);
    out->set_stamp(command.stamp);
    *out->mutable_estimate() = PostureToProto(command.estimate);
    out->set_curvature(command.curvature);
    out->set_speed(command.speed);
    out->set_lateral_error(command.lateral_error);
    out->set_heading_error(command.heading_error);
    out->set_remaining(command.remaining);
    out->set_state(DockStateToProto(command.state));
    out->set_path_id(command.path_id);
  }
};

}  // namespace

v1::DockState DockStateToProto(DockingState state) {
  switch (state) {
    case DockingState::kLocalizing:
      return v1::DOCK_STATE_LOCALIZING;
    case DockingState::kFollowing:
      return v1::DOCK_STATE_FOLLOWING;
    case DockingState::kFinalApproach:
      return v1::DOCK_STATE_FINAL_APPROACH;
    case DockingState::kDocked:
      return v1::DOCK_STATE_DOCKED;
    case DockingState::kAborted:
      return v1::DOCK_STATE_ABORTED;
  }
  return v1::DOCK_STATE_ABORTED;
}

std::optional<DockingState> DockStateFromProto(v1::DockState state) {
  switch (state) {
    case v1::DOCK_STATE_LOCALIZING:
      return DockingState::kLocalizing;
    case v1::DOCK_STATE_FOLLOWING:
      return DockingState::kFollowing;
    case v1::DOCK_STATE_FINAL_APPROACH:
      return DockingState::kFinalApproach;
    case v1::DOCK_STATE_DOCKED:
      return DockingState::kDocked;
    case v1::DOCK_STATE_ABORTED:
      return DockingState::kAborted;
    default:
      return std::nullopt;
  }
}

namespace {

// One table for both directions of the end causes.
constexpr std::pair<DockEndCause, v1::DockEndCause> kEndCauses[] = {
    {DockEndCause::kDocked, v1::DOCK_END_CAUSE_DOCKED},
    {DockEndCause::kPalletNotFound, v1::DOCK_END_CAUSE_PALLET_NOT_FOUND},
    {DockEndCause::kNoPath, v1::DOCK_END_CAUSE_NO_PATH},
    {DockEndCause::kTimeout, v1::DOCK_END_CAUSE_TIMEOUT},
    {DockEndCause::kTrackingError, v1::DOCK_END_CAUSE_TRACKING_ERROR},
    {DockEndCause::kReplanFailed, v1::DOCK_END_CAUSE_REPLAN_FAILED},
    {DockEndCause::kInvalidEstimate, v1::DOCK_END_CAUSE_INVALID_ESTIMATE},
    {DockEndCause::kCancelledByTruck, v1::DOCK_END_CAUSE_CANCELLED},
    {DockEndCause::kStreamEnded, v1::DOCK_END_CAUSE_STREAM_ENDED},
    {DockEndCause::kBadInput, v1::DOCK_END_CAUSE_BAD_INPUT},
    {DockEndCause::kRateLimited, v1::DOCK_END_CAUSE_RATE_LIMITED},
    {DockEndCause::kIdleTimeout, v1::DOCK_END_CAUSE_IDLE_TIMEOUT},
};

}  // namespace

v1::DockEndCause DockEndCauseToProto(DockEndCause cause) {
  for (const auto& [core, proto] : kEndCauses)
    if (core == cause) return proto;
  return v1::DOCK_END_CAUSE_UNSPECIFIED;
}

DockEndCause DockEndCauseFromProto(v1::DockEndCause cause) {
  for (const auto& [core, proto] : kEndCauses)
    if (proto == cause) return core;
  return DockEndCause::kNone;
}

v1::DockResponse DockingEventToProto(const DockingEvent& event) {
  v1::DockResponse response;
  std::visit(ToResponse{&response}, event);
  return response;
}

}  // namespace palletdock
