#include "client/lib/resumable_dock_stream.h"

#include <cmath>

namespace palletdock::client {
namespace {

// Planar pose algebra for the restart prior; the client library stays free
// of palletdock's core.
struct Pose {
  double x = 0.0, y = 0.0, theta = 0.0;
};

Pose Compose(const Pose& a, const Pose& b) {
  const double c = std::cos(a.theta), s = std::sin(a.theta);
  return {a.x + c * b.x - s * b.y, a.y + s * b.x + c * b.y, a.theta + b.theta};
}

Pose Inverse(const Pose& p) {
  const double c = std::cos(p.theta), s = std::sin(p.theta);
  return {-c * p.x - s * p.y, s * p.x - c * p.y, -p.theta};
}

Pose FromProto(const v1::Pose2D& p) { return {p.x(), p.y(), p.theta()}; }
Pose FromProto(const v1::Posture& p) { return {p.x(), p.y(), p.theta()}; }

v1::Pose2D ToProto(const Pose& p) {
  v1::Pose2D proto;
  proto.set_x(p.x);
  proto.set_y(p.y);
  proto.set_theta(std::remainder(p.theta, 2.0 * M_PI));
  return proto;
}

bool Retryable(grpc::StatusCode code) {
  // What a dead server, a cut connection or the server's takeover of the
  // stream by a newer one look like.
  return code == grpc::StatusCode::UNAVAILABLE || code == grpc::StatusCode::CANCELLED ||
         code == grpc::StatusCode::UNKNOWN;
}

}  // namespace

bool ResumeOptions::IsValid(std::string* error) const { return backoff.IsValid(error); }

grpc::Status ResumableDockStream::Open(PalletdockClient* client, const v1::DockStart& start,
                                       const ResumeOptions& options,
                                       std::unique_ptr<ResumableDockStream>* stream,
                                       v1::DockResponse* first) {
  if (std::string error; !options.IsValid(&error))
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, error);
  std::unique_ptr<ResumableDockStream> s(new ResumableDockStream(client, start, options));
  grpc::Status status = client->OpenDock(start, options.backoff, &s->stream_, first);
  if (!status.ok()) return status;
  s->Observe(first);
  *stream = std::move(s);
  return grpc::Status::OK;
}

bool ResumableDockStream::Send(const v1::DockRequest& request) {
  if (down_ || final_status_) return false;
  if (request.has_odometry()) {
    if (!first_odometry_) first_odometry_ = request.odometry().posture();
    last_odometry_ = request.odometry().posture();
  }
  if (stream_->Send(request)) return true;
  down_ = true;
  return false;
}

bool ResumableDockStream::Read(v1::DockResponse* response) {
  if (down_ || final_status_) return false;
  if (stream_->Read(response)) {
    Observe(response);
    return true;
  }
  down_ = true;
  return false;
}

void ResumableDockStream::Observe(v1::DockResponse* response) {
  if (response->has_path()) current_path_id_ = response->path_id();
  if (response->has_state()) {
    const v1::DockState state = response->state().state();
    ended_ = state == v1::DOCK_STATE_DOCKED || state == v1::DOCK_STATE_ABORTED;
  }
  if (response->has_localization() && response->localization().applied() &&
      response->localization().has_pallet_in_odometry())
    pallet_in_odometry_ = response->localization().pallet_in_odometry();
  if (response->has_command()) {
    v1::DockCommand* command = response->mutable_command();
    const bool current = command->path_id() != 0 && command->path_id() == current_path_id_;
    if (!current) {
      if (command->path_id() != 0 || command->speed() != 0.0) ++stale_commands_dropped_;
      command->set_speed(0.0);
      command->set_curvature(0.0);
    }
  }
}

void ResumableDockStream::Drain() {
  if (final_status_) return;
  v1::DockResponse response;
  while (stream_->Read(&response)) Observe(&response);
  final_status_ = stream_->Finish();
}

bool ResumableDockStream::link_broken() {
  if (!down_) return false;
  Drain();
  return !ended_ && Retryable(final_status_->error_code());
}

v1::DockStart ResumableDockStream::RestartMessage() const {
  v1::DockStart start = start_;
  const Pose mounting = start_.has_sensor_mounting() ? FromProto(start_.sensor_mounting()) : Pose{};
  if (!last_odometry_) return start;  // the truck has not moved: same prior
  const Pose sensor_now = Compose(FromProto(*last_odometry_), mounting);
  Pose pallet_in_odometry;
  if (pallet_in_odometry_) {
    pallet_in_odometry = FromProto(*pallet_in_odometry_);
  } else {
    // Never localized: the start's prior, carried along the odometry.
    const Pose sensor_at_start = Compose(FromProto(*first_odometry_), mounting);
    pallet_in_odometry = Compose(sensor_at_start, FromProto(start_.pallet_prior()));
  }
  *start.mutable_pallet_prior() = ToProto(Compose(Inverse(sensor_now), pallet_in_odometry));
  return start;
}

grpc::Status ResumableDockStream::Reconnect(v1::DockResponse* first) {
  if (!link_broken())
    return grpc::Status(grpc::StatusCode::FAILED_PRECONDITION,
                        "Reconnect: the stream is over, not broken");
  v1::DockRequest resume;
  resume.mutable_resume()->set_truck_id(start_.truck_id());
  resume.mutable_resume()->set_token(stream_->session().token());
  std::unique_ptr<DockStream> next;
  // The session's path comes again with its state; until then no command
  // may move the truck.
  current_path_id_ = 0;
  grpc::Status status = client_->OpenDockWith(resume, options_.backoff, &next, first);
  bool restarted = false;
  if (status.error_code() == grpc::StatusCode::NOT_FOUND && options_.restart_when_unknown) {
    const v1::DockStart start = RestartMessage();
    status = client_->OpenDock(start, options_.backoff, &next, first);
    restarted = true;
    if (status.ok()) {
      // The new docking's prior is relative to where the truck stands now.
      start_ = start;
      first_odometry_ = last_odometry_;
      pallet_in_odometry_.reset();
    }
  }
  if (!status.ok()) return status;
  stream_ = std::move(next);
  down_ = false;
  ended_ = false;
  final_status_.reset();
  if (restarted)
    ++restarts_;
  else
    ++resumes_;
  Observe(first);
  return grpc::Status::OK;
}

void ResumableDockStream::CloseSend() {
  if (!down_ && !final_status_) stream_->CloseSend();
}

grpc::Status ResumableDockStream::Finish() {
  Drain();
  return *final_status_;
}

}  // namespace palletdock::client
