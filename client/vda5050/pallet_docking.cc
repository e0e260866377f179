#include "client/vda5050/pallet_docking.h"

#include <cmath>
#include <memory>

#include "proto/convert/path_adapter.h"
#include "proto/convert/pose_adapter.h"

namespace palletdock::vda5050 {
namespace {

Pose2d FromProto(const v1::Pose2D& p) { return {p.x(), p.y(), p.theta()}; }

}  // namespace

void PalletDocking::BrakeToStand() {
  for (int k = 0; k < 1000 && std::abs(vehicle_->Speed()) > 1e-3; ++k) vehicle_->Cycle(0.0, 0.0);
}

DockingReport PalletDocking::Localize(const std::string& model,
                                      const std::function<Vehicle::Drive()>& control,
                                      v1::Pose2D* pallet_in_lidar) {
  DockingReport report;
  BrakeToStand();
  vehicle_->TakeScan();  // one taken while still rolling
  v1::LocalizeCall call;
  call.mutable_request()->set_model(model);
  // Fresh scans from the standing truck, a few cycles' worth.
  for (int k = 0; k < 10000 && call.request().scans_size() < options_.localize_scans; ++k) {
    if (control() == Vehicle::Drive::kStop) {
      report.outcome = {false, "cancelled", "actionCancelled"};
      return report;
    }
    vehicle_->Cycle(0.0, 0.0);
    if (std::optional<v1::LaserScan> scan = vehicle_->TakeScan())
      *call.mutable_request()->add_scans() = std::move(*scan);
  }
  if (call.request().scans_size() == 0) {
    report.outcome = {false, "the vehicle gave no LIDAR scan", "vehicleError"};
    return report;
  }
  const Pose2d standing = vehicle_->MapPose();
  v1::LocalizeReply reply;
  const grpc::Status status = client_->Localize(call, &reply, options_.call_timeout);
  if (!status.ok()) {
    report.outcome = {false, "palletdockd: " + client::DescribeCallError(status, client_->target()),
                      "palletdockError"};
    return report;
  }
  const v1::LocalizeResult& result = reply.result();
  report.outcome = LocalizationOutcome(result);
  const Pose2d mounting = vehicle_->SensorMounting();
  if (result.pallets_size() > 0) {
    report.pallet_seen = true;
    *pallet_in_lidar = result.pallets(0).pose();
    report.entry_face = result.pallets(0).entry_face();
    report.match_ratio = result.pallets(0).match_ratio();
  } else if (result.has_best_rejected() &&
             result.verdict_code() != v1::LOCALIZE_VERDICT_NOTHING_FOUND &&
             result.best_rejected().has_pose()) {
    report.pallet_seen = true;  // a pallet, though not one to pick
    *pallet_in_lidar = result.best_rejected().pose();
    report.entry_face = result.best_rejected().entry_face();
  }
  if (report.pallet_seen) {
    report.pallet_in_vehicle = Compose(mounting, FromProto(*pallet_in_lidar));
    report.pallet_on_map = Compose(standing, report.pallet_in_vehicle);
  }
  return report;
}

DockingReport PalletDocking::Detect(const std::string& model,
                                    const std::function<Vehicle::Drive()>& control) {
  v1::Pose2D pallet;
  return Localize(model, control, &pallet);
}

DockingReport PalletDocking::Dock(const std::string& model,
                                  const std::function<Vehicle::Drive()>& control) {
  // Each pause ends the stream; the docking then starts over from where the
  // truck stands. Bounded: a master control pausing forever ends it too.
  for (int attempt = 0; attempt < 100; ++attempt) {
    v1::Pose2D pallet;
    DockingReport report = Localize(model, control, &pallet);
    if (!report.outcome.ok) return report;
    const StreamEnd end = RunStream(model, pallet, control, &report);
    if (end == StreamEnd::kCancelled) {
      report.outcome = {false, "cancelled", "actionCancelled"};
      return report;
    }
    if (end == StreamEnd::kEnded) return report;
    for (int k = 0; control() == Vehicle::Drive::kHold; ++k) vehicle_->Cycle(0.0, 0.0);
  }
  DockingReport report;
  report.outcome = {false, "docking interrupted by too many pauses", "dockingFailed"};
  return report;
}

PalletDocking::StreamEnd PalletDocking::RunStream(const std::string& model, const v1::Pose2D& prior,
                                                  const std::function<Vehicle::Drive()>& control,
                                                  DockingReport* report) {
  v1::DockStart start;
  start.set_truck_id(options_.truck_id);
  start.set_model(model);
  *start.mutable_pallet_prior() = prior;
  *start.mutable_sensor_mounting() = PoseToProto(vehicle_->SensorMounting());
  start.mutable_vehicle()->set_stopping_lag(vehicle_->StoppingLag());
  std::unique_ptr<client::ResumableDockStream> stream;
  v1::DockResponse response;
  const grpc::Status opened =
      client::ResumableDockStream::Open(client_, start, options_.resume, &stream, &response);
  if (!opened.ok()) {
    report->outcome = {false,
                       "palletdockd: " + client::DescribeCallError(opened, client_->target()),
                       "palletdockError"};
    return StreamEnd::kEnded;
  }
  v1::DockState state = v1::DOCK_STATE_LOCALIZING;
  std::string reason;
  std::optional<v1::Pose2D> pallet_in_odometry;
  // The server's estimate of the control point (odometry corrected by the
  // re-localizations), the pallet's partner in the odometry frame.
  std::optional<v1::Posture> estimate;
  Pose2d odometry_at_estimate;
  // Notes what a response says; true at the docking's end.
  auto handle = [&](const v1::DockResponse& r) {
    if (r.has_state()) {
      state = r.state().state();
      reason = r.state().reason();
    } else if (r.has_localization()) {
      if (r.localization().applied()) pallet_in_odometry = r.localization().pallet_in_odometry();
      if (!r.localization().initial() && r.localization().applied()) ++report->relocalizations;
    }
    return state == v1::DOCK_STATE_DOCKED || state == v1::DOCK_STATE_ABORTED;
  };
  // Cancels from this side (pause, cancelOrder) and reads to the end.
  auto cancel = [&](const std::string& why) {
    BrakeToStand();
    v1::DockRequest request;
    request.mutable_cancel()->set_reason(why);
    stream->Send(request);
    stream->CloseSend();
    for (int k = 0; k < 100000 && stream->Read(&response); ++k) handle(response);
    stream->Finish();
  };
  bool over = handle(response);
  Vehicle::Odometry odometry = vehicle_->CurrentOdometry();
  const double deadline = odometry.stamp + options_.max_docking_time;
  std::uint64_t sequence = 0;
  double speed = 0.0, curvature = 0.0;
  while (!over) {
    const Vehicle::Drive what = control();
    if (what == Vehicle::Drive::kStop) {
      cancel("cancelled by master control");
      return StreamEnd::kCancelled;
    }
    // Paused: the truck stands (zero applied whatever the server commands)
    // while the stream goes on, scans and odometry included, so that the
    // docking resumes from where it stands when the pause ends.
    const bool hold = what == Vehicle::Drive::kHold;
    if (odometry.stamp > deadline) {
      cancel("docking took too long");
      report->outcome = {
          false, "docking took longer than " + std::to_string(options_.max_docking_time) + " s",
          "dockingFailed"};
      return StreamEnd::kEnded;
    }
    bool link_up = true;
    if (std::optional<v1::LaserScan> scan = vehicle_->TakeScan()) {
      v1::DockRequest request;
      *request.mutable_scan() = std::move(*scan);
      link_up = stream->Send(request);
    }
    if (link_up) {
      v1::DockRequest request;
      v1::Odometry* o = request.mutable_odometry();
      o->set_stamp(odometry.stamp);
      o->set_sequence(++sequence);
      *o->mutable_posture() = PostureToProto(odometry.posture);
      link_up = stream->Send(request);
    }
    // The command of this update (or the end).
    bool answered = false;
    while (link_up && !answered && !over) {
      if (!stream->Read(&response)) {
        link_up = false;
        break;
      }
      over = handle(response);
      if (response.has_command() && response.command().sequence() == sequence) {
        answered = true;
        speed = response.command().speed();
        curvature = response.command().curvature();
        if (response.command().has_estimate()) {
          estimate = response.command().estimate();
          odometry_at_estimate = odometry.posture.pose();
        }
      }
    }
    if (over) break;
    if (!link_up) {
      if (!stream->link_broken()) break;  // the server ended the stream
      // Nothing steers the truck while the link is down: it stands.
      speed = curvature = 0.0;
      BrakeToStand();
      ++report->reconnects;
      const grpc::Status again = stream->Reconnect(&response);
      if (!again.ok()) {
        report->outcome = {false,
                           "palletdockd: " + client::DescribeCallError(again, client_->target()),
                           "palletdockError"};
        return StreamEnd::kEnded;
      }
      over = handle(response);
      odometry = vehicle_->CurrentOdometry();
      continue;
    }
    // Standing, the steering keeps its curvature: the plan goes on from it.
    odometry = vehicle_->Cycle(hold ? 0.0 : speed, curvature);
  }
  // A docking the server ended during a pause (its timeout) starts over
  // once the pause is over.
  if (state == v1::DOCK_STATE_ABORTED && control() == Vehicle::Drive::kHold) {
    stream->CloseSend();
    for (int k = 0; k < 100000 && stream->Read(&response); ++k) handle(response);
    stream->Finish();
    return StreamEnd::kPaused;
  }
  BrakeToStand();
  stream->CloseSend();
  for (int k = 0; k < 100000 && stream->Read(&response); ++k) handle(response);
  stream->Finish();
  report->outcome = DockingEndOutcome(state, reason);
  if (pallet_in_odometry) {
    // Where the server put the truck at its last command, moved on by what
    // odometry saw since (the drive rolls on after the stop), or else where
    // odometry alone puts it.
    const Pose2d now = vehicle_->CurrentOdometry().posture.pose();
    const Pose2d truck = estimate ? Compose(Pose2d{estimate->x(), estimate->y(), estimate->theta()},
                                            Compose(odometry_at_estimate.Inverse(), now))
                                  : now;
    report->pallet_in_vehicle = Compose(truck.Inverse(), FromProto(*pallet_in_odometry));
  }
  return StreamEnd::kEnded;
}

}  // namespace palletdock::vda5050
