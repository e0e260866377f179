// The Dock handler's methods per message kind (see DockHandler).
#include <optional>
#include <string>
#include <utility>

#include "server/dock_handler.h"
#include "server/dock_localizations.h"
#include "server/grpc_status.h"

namespace palletdock::server {

grpc::Status DockHandler::AdmitMessage() const {
  TruckLimits& limits = *parts().truck_limits;
  if (limits.stream_messages.Admit(slot_->truck_id)) return grpc::Status::OK;
  parts().metrics->Increment("palletdock_rate_limited_total",
                             {{"rpc", "Dock"}, {"limit", "stream_messages"}});
  return grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                      RateLimitMessage(slot_->truck_id, "rate_limits.stream_messages",
                                       limits.stream_messages.limit()));
}

grpc::Status DockHandler::Dispatch(const v1::DockRequest& request) {
  switch (request.kind_case()) {
    case v1::DockRequest::kOdometry:
      return OnOdometry(request.odometry());
    case v1::DockRequest::kScan:
      return OnScan(request.scan());
    case v1::DockRequest::kImage:
      return OnImage(request.image());
    case v1::DockRequest::kCancel:
      return OnCancel(request.cancel());
    case v1::DockRequest::kStart:
      return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                          "start: sent twice (a stream serves one docking)");
    case v1::DockRequest::kResume:
      return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                          "resume: only the first message of a stream may be resume");
    case v1::DockRequest::KIND_NOT_SET:
      break;
  }
  return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "kind: empty request");
}

// Every odometry update is answered at once with one command.
grpc::Status DockHandler::OnOdometry(const v1::Odometry& odometry) {
  StatusOr<Posture> posture = PrepareOdometry(odometry);
  if (!posture.ok()) return ToGrpcStatus(posture.status());
  slot_->session->OnOdometry(
      *posture, odometry.stamp(), odometry.sequence(),
      odometry.has_command_delay() ? std::optional<double>(odometry.command_delay()) : std::nullopt,
      &events_);
  SendAnswers(/*control_cycle=*/true);
  return grpc::Status::OK;
}

// A scan starts a localization on the pool when the session wants one.
grpc::Status DockHandler::OnScan(const v1::LaserScan& message) {
  StatusOr<LaserScan> scan = PrepareDockScan(message, parts().options->limits);
  if (!scan.ok()) return ToGrpcStatus(scan.status());
  const std::optional<double> stamp =
      message.has_stamp() ? std::optional<double>(message.stamp()) : std::nullopt;
  std::optional<SessionLocalization> job = slot_->session->OnScan(std::move(scan).value(), stamp);
  if (job && !SubmitDockLocalization(parts(), *slot_, std::move(*job)))
    slot_->session->OnLocalizationRefused();
  SendAnswers();
  return grpc::Status::OK;
}

// A camera image is kept (the latest few) for the localizations' vision
// filter, or dropped when the server's image memory is full.
grpc::Status DockHandler::OnImage(const v1::DockImage& message) {
  const RequestLimits& limits = parts().options->limits;
  // The oldest kept image goes first, so that its bytes count for the new one.
  if (slot_->calibration && slot_->images.size() >= ImagesKept(*slot_->calibration, limits))
    slot_->images.pop_front();
  StatusOr<StampedImage> image =
      PrepareDockImage(message, slot_->calibration, limits, parts().image_budget);
  if (!image.ok()) return ToGrpcStatus(image.status());
  if (image->bgr) {
    slot_->images.push_back(std::move(image).value());
    return grpc::Status::OK;
  }
  parts().metrics->Increment("palletdock_images_dropped_total", {{"reason", "memory"}});
  if (!dropped_logged_) {  // one log line per stream, the counter counts each
    LogEvent("dock_image_dropped", {{"truck", slot_->truck_id},
                                    {"reason", "limits.max_image_memory_bytes reached"},
                                    {"used_bytes", std::to_string(parts().image_budget->used())}});
    dropped_logged_ = true;
  }
  return grpc::Status::OK;
}

grpc::Status DockHandler::OnCancel(const v1::DockCancel& cancel) {
  // Kept for the fleet page and logged: cut as error texts are.
  slot_->session->Cancel(
      DockEndCause::kCancelledByTruck,
      cancel.reason().empty() ? "by the truck" : CappedText(cancel.reason(), kMaxErrorMessageBytes),
      &events_);
  SendAnswers();
  return grpc::Status::OK;
}

}  // namespace palletdock::server
