#include "server/dock_kind_names.h"

namespace palletdock::server {

const char* KindName(v1::DockRequest::KindCase kind) {
  switch (kind) {
    case v1::DockRequest::kStart:
      return "start";
    case v1::DockRequest::kScan:
      return "scan";
    case v1::DockRequest::kOdometry:
      return "odometry";
    case v1::DockRequest::kCancel:
      return "cancel";
    case v1::DockRequest::kImage:
      return "image";
    case v1::DockRequest::kResume:
      return "resume";
    case v1::DockRequest::KIND_NOT_SET:
      break;
  }
  return "empty";
}

const char* KindName(v1::DockResponse::KindCase kind) {
  switch (kind) {
    case v1::DockResponse::kState:
      return "state";
    case v1::DockResponse::kLocalization:
      return "localization";
    case v1::DockResponse::kPath:
      return "path";
    case v1::DockResponse::kCommand:
      return "command";
    case v1::DockResponse::kSession:
      return "session";
    case v1::DockResponse::KIND_NOT_SET:
      break;
  }
  return "empty";
}

const char* DockingsCauseLabel(DockEndCause cause) {
  if (cause == DockEndCause::kIdleTimeout) return "idle";
  if (cause == DockEndCause::kDocked) return "docked";
  if (IsCancellation(cause)) return "cancelled";
  return "failure";
}

}  // namespace palletdock::server
