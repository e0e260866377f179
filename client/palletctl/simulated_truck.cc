#include "client/palletctl/simulated_truck.h"

#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <thread>

#include "client/palletctl/network_emulation.h"
#include "core/common/random.h"
#include "core/model/builtin_models.h"
#include "core/planning/docking_goal.h"
#include "core/sim/camera_renderer.h"
#include "core/sim/differential_drive_model.h"
#include "core/sim/lidar_simulator.h"
#include "core/sim/scanner.h"
#include "core/sim/scene_appearance.h"
#include "core/sim/tricycle_forklift_model.h"
#include "proto/convert/calibration_adapter.h"
#include "proto/convert/docking_adapter.h"
#include "proto/convert/json_io.h"
#include "proto/convert/model_adapter.h"
#include "proto/convert/path_adapter.h"
#include "proto/convert/pose_adapter.h"
#include "proto/convert/scan_adapter.h"

namespace palletdock::palletctl {
namespace {

constexpr double kPhysicsStep = 0.005;  // s

std::unique_ptr<VehicleModel> MakeVehicle(const SimulatedTruckOptions& options) {
  const Posture start;
  if (options.vehicle == VehicleKind::kForklift) {
    StatusOr<TricycleForkliftModel> m =
        TricycleForkliftModel::Create(start, TricycleForkliftOptions{}, options.seed);
    return m.ok() ? std::make_unique<TricycleForkliftModel>(std::move(m).value()) : nullptr;
  }
  StatusOr<DifferentialDriveModel> m =
      DifferentialDriveModel::Create(start, DifferentialDriveOptions{}, options.seed);
  return m.ok() ? std::make_unique<DifferentialDriveModel>(std::move(m).value()) : nullptr;
}

}  // namespace

bool SimulatedTruckOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error != nullptr) *error = message;
    return false;
  };
  if (truck_id.empty()) return fail("truck id: empty");
  if (!pallet.IsFinite()) return fail("pallet: not finite");
  if (!(scan_rate > 0.0 && scan_rate <= 1000.0)) return fail("scan rate: must be in (0, 1000] Hz");
  if (!(odometry_rate >= scan_rate && odometry_rate <= 1000.0))
    return fail("odometry rate: must be in [scan rate, 1000] Hz");
  if (!(max_time > 0.0 && std::isfinite(max_time))) return fail("max time: must be positive");
  if (footprint_rays < 2 || footprint_rays > 64) return fail("footprint rays: must be in [2, 64]");
  if (!(image_rate >= 0.0 && image_rate <= scan_rate))
    return fail("image rate: must be in [0, scan rate] Hz");
  if (std::string e; !resume.IsValid(&e)) return fail("resume: invalid backoff");
  if (!(std::isfinite(max_message_rate) && max_message_rate >= 0.0))
    return fail("max message rate: must be >= 0 (0: unpaced)");
  if (std::string e; !network.IsValid(&e)) return fail("network " + e);
  return true;
}

namespace {

// The scene as the truck's sensors see it from `sensor` (the LIDAR frame):
// the camera renderer takes scenes in that frame.
Scene SceneFrom(const Scene& world, const Pose2d& sensor) {
  const Pose2d inverse = sensor.Inverse();
  Scene local = world;
  for (ScenePallet& p : local.pallets) p.pose = Compose(inverse, p.pose);
  for (SceneBox& b : local.boxes) b.pose = Compose(inverse, b.pose);
  return local;
}

// While the link is down the truck brakes to a stand for this long (truck
// time) before it reconnects: nothing steers it.
constexpr double kStandStillSeconds = 1.0;

// One docking of the simulated truck, in steps: set up the scene and the
// sensors, open the stream, then tick (sensors queued, the emulated network
// exchanging both ways, the vehicle stepped) until the end, reconnecting
// after a broken link.
class TruckRun {
 public:
  TruckRun(client::PalletdockClient& client, const SimulatedTruckOptions& options)
      : client_(client),
        options_(options),
        uplink_(options.network, Rng::Derive(options.seed, 21)),
        downlink_(options.network, Rng::Derive(options.seed, 22)),
        scan_rng_(Rng::Derive(options.seed, 7)) {}

  SimulatedTruckResult Run();

 private:
  bool SetUp();
  v1::DockStart StartMessage() const;
  void Record(const v1::DockRequest& request);
  void Handle(const v1::DockResponse& r);
  void HandleLocalization(const v1::DockLocalization& l);
  bool Exchange(double now);
  bool SendDue(double now);
  bool AwaitCommand(double sent_at, std::chrono::steady_clock::time_point sent,
                    std::uint64_t sequence);
  void DeliverDue(double now);
  bool QueueSensors(std::uint64_t tick, double t);
  void QueueImage(std::uint64_t tick, double t);
  bool Reconnect(std::uint64_t* tick);
  void Pace(double t);
  void Finish(std::uint64_t tick);

  client::PalletdockClient& client_;
  const SimulatedTruckOptions& options_;
  SimulatedTruckResult result_;
  std::unique_ptr<VehicleModel> vehicle_;
  Scene scene_;
  ScannerSpec scanner_ = SickS3000();
  std::optional<CameraRenderer> camera_;
  SceneAppearance appearance_;
  std::unique_ptr<client::ResumableDockStream> stream_;
  v1::DockResponse response_;
  // The emulated network (no delay and no loss by default): requests wait in
  // the uplink until their delivery time on the truck's clock, the server's
  // answers in the downlink. The server's own time counts as none on that
  // clock: after delivering an odometry update the truck waits (in wall
  // time) for its command, which then travels the downlink.
  DelayLine<v1::DockRequest> uplink_;
  DelayLine<v1::DockResponse> downlink_;
  Rng scan_rng_;
  // The truck's true pose at each scan's stamp, for fit_errors.
  std::map<double, Pose2d> scan_truth_;
  double dt_ = 0.0;  // s between odometry updates
  int scan_every_ = 1, image_every_ = 0, substeps_ = 1;
  double step_ = 0.0;  // s of physics
  std::chrono::steady_clock::time_point wall_start_;
  double paced_wall_ = 0.0;  // s of wall time the messages sent so far may take
  VehicleCommand command_;
  std::uint64_t applied_sequence_ = 0;
  bool any_applied_ = false;
  double applied_delay_ = 0.0;  // of the command in force, truck clock
  bool stream_over_ = false;    // the server ended the stream: no more sends
  int sent_this_tick_ = 0;
};

bool TruckRun::SetUp() {
  vehicle_ = MakeVehicle(options_);
  const PalletModel model = options_.model.value_or(*BuiltinModel("euro"));
  scene_.pallets.push_back({model, options_.pallet});
  scene_.boxes = options_.boxes;
  scanner_.footprint_rays = options_.footprint_rays;
  if (options_.image_rate > 0.0) {
    StatusOr<CameraRenderer> renderer = CameraRenderer::Create(SimulatedForkliftCamera());
    if (!renderer.ok()) {
      result_.status = grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                                    "simulated camera: " + renderer.status().message());
      return false;
    }
    camera_.emplace(std::move(renderer).value());
    appearance_ = DrawAppearance(scene_, Rng::Derive(options_.seed, 11));
  }
  dt_ = 1.0 / options_.odometry_rate;
  scan_every_ =
      std::max(1, static_cast<int>(std::lround(options_.odometry_rate / options_.scan_rate)));
  image_every_ =
      options_.image_rate > 0.0
          ? std::max(1, static_cast<int>(std::lround(options_.odometry_rate / options_.image_rate)))
          : 0;
  substeps_ = std::max(1, static_cast<int>(std::lround(dt_ / kPhysicsStep)));
  step_ = dt_ / substeps_;
  return true;
}

v1::DockStart TruckRun::StartMessage() const {
  v1::DockStart start;
  start.set_truck_id(options_.truck_id);
  if (!options_.model)
    start.set_model("euro");
  else if (BuiltinModel(options_.model->name()).ok())
    start.set_model(options_.model->name());
  else
    *start.mutable_model_definition() = ModelToProto(*options_.model);
  *start.mutable_pallet_prior() =
      PoseToProto({options_.pallet.x + options_.prior_position_error, options_.pallet.y,
                   options_.pallet.theta + options_.prior_heading_error});
  *start.mutable_sensor_mounting() = PoseToProto({});
  // The drive's lag, as any truck knows its own: the server times the stop by it.
  start.mutable_vehicle()->set_stopping_lag(options_.vehicle == VehicleKind::kForklift
                                                ? TricycleForkliftOptions{}.drive_lag
                                                : DifferentialDriveOptions{}.wheel_lag);
  if (camera_) *start.mutable_calibration() = CalibrationToProto(camera_->calibration());
  return start;
}

void TruckRun::Record(const v1::DockRequest& request) {
  if (options_.record != nullptr)
    std::fprintf(options_.record, "%s\n", MessageToJson(request).c_str());
}

void TruckRun::HandleLocalization(const v1::DockLocalization& l) {
  ++result_.localizations;
  const auto truth = scan_truth_.find(l.scan_stamp());
  if (truth != scan_truth_.end() && l.result().accepted() && l.result().pallets_size() > 0) {
    const v1::Pose2D& p = l.result().pallets(0).pose();
    const Pose2d seen = Compose(truth->second.Inverse(), options_.pallet);
    const Pose2d error = Compose(seen.Inverse(), {p.x(), p.y(), p.theta()});
    result_.fit_errors.push_back({l.initial(), l.applied(), error.x, error.y, error.theta});
  }
  if (!l.initial() && l.applied()) ++result_.relocalizations_applied;
  result_.max_points_removed_by_vision =
      std::max(result_.max_points_removed_by_vision, l.diagnostics().points_removed_by_filter());
}

void TruckRun::Handle(const v1::DockResponse& r) {
  if (options_.observer) options_.observer(r);
  if (r.has_state()) {
    result_.final_state = DockStateFromProto(r.state().state());
    result_.cause = DockEndCauseFromProto(r.state().cause());
    result_.reason = r.state().reason();
  } else if (r.has_localization()) {
    HandleLocalization(r.localization());
  } else if (r.has_path()) {
    result_.streams.back().paths.push_back(r.path_id());
  }
}

// Reads until the command of odometry `sequence` comes, every answer going
// to the downlink; false when the link went down.
bool TruckRun::AwaitCommand(double sent_at, std::chrono::steady_clock::time_point sent,
                            std::uint64_t sequence) {
  for (bool answered = false; !answered;) {
    if (!stream_->Read(&response_)) {
      if (!stream_->link_broken()) {
        stream_over_ = true;
        return true;
      }
      return false;
    }
    if (response_.has_command() && response_.command().sequence() == sequence) {
      answered = true;
      ++result_.commands_received;
      if (options_.commands_counter != nullptr) ++*options_.commands_counter;
      result_.command_latencies.push_back(
          std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count());
    }
    downlink_.Push(sent_at, response_, response_.has_command());
  }
  return true;
}

// Sends the requests due at `now`; false when the link went down.
bool TruckRun::SendDue(double now) {
  while (!stream_over_) {
    std::optional<std::pair<double, v1::DockRequest>> due = uplink_.PopDue(now);
    if (!due) break;
    const v1::DockRequest& request = due->second;
    const auto sent = std::chrono::steady_clock::now();
    if (!stream_->Send(request)) {
      if (!stream_->link_broken()) {
        stream_over_ = true;
        break;
      }
      return false;
    }
    ++sent_this_tick_;
    if (request.has_scan()) ++result_.scans_sent;
    if (request.has_image()) ++result_.images_sent;
    if (!request.has_odometry()) continue;
    ++result_.odometry_sent;
    if (!AwaitCommand(due->first, sent, request.odometry().sequence())) return false;
  }
  return true;
}

// Applies the answers due at `now`: the newest command steers.
void TruckRun::DeliverDue(double now) {
  while (std::optional<std::pair<double, v1::DockResponse>> due = downlink_.PopDue(now)) {
    const v1::DockResponse& r = due->second;
    if (r.has_command() && (!any_applied_ || r.command().sequence() > applied_sequence_)) {
      any_applied_ = true;
      applied_sequence_ = r.command().sequence();
      // Its odometry was stamped sequence * dt (the tick's time).
      applied_delay_ = std::max(0.0, now - static_cast<double>(applied_sequence_) * dt_);
      command_.speed = r.command().speed();
      command_.curvature = r.command().curvature();
      if (command_.speed != 0.0) result_.streams.back().driven_paths.insert(r.command().path_id());
    }
    Handle(r);
  }
}

// Delivers what is due at `now` both ways; false when the link went down.
bool TruckRun::Exchange(double now) {
  if (!SendDue(now)) return false;
  DeliverDue(now);
  return true;
}

void TruckRun::QueueImage(std::uint64_t tick, double t) {
  StatusOr<RenderedImage> image = camera_->Render(SceneFrom(scene_, vehicle_->truth().pose()),
                                                  appearance_, Lighting(), options_.seed + tick);
  std::vector<unsigned char> png;
  if (image.ok() && cv::imencode(".png", image->bgr, png)) {
    v1::DockRequest request;
    request.mutable_image()->set_stamp(t);
    request.mutable_image()->mutable_image()->set_data(png.data(), png.size());
    uplink_.Push(t, std::move(request), true);
  }
}

// The tick's scan, image and odometry onto the uplink; false (result_.status
// says why) when the LIDAR cannot be simulated.
bool TruckRun::QueueSensors(std::uint64_t tick, double t) {
  if (tick % scan_every_ == 0) {
    const Posture truth = vehicle_->truth();
    StatusOr<LidarSimulator> lidar = LidarSimulator::Create(scene_, scanner_, truth.pose());
    if (!lidar.ok()) {
      result_.status = grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                                    "simulated LIDAR: " + lidar.status().message());
      return false;
    }
    v1::DockRequest request;
    *request.mutable_scan() = ScanToProto(lidar->Scan(scan_rng_, t));
    scan_truth_[request.scan().stamp()] = truth.pose();
    Record(request);
    uplink_.Push(t, std::move(request), true);
  }
  if (camera_ && tick % image_every_ == 0) QueueImage(tick, t);
  v1::DockRequest request;
  v1::Odometry* odometry = request.mutable_odometry();
  odometry->set_stamp(t);
  odometry->set_sequence(tick);
  if (any_applied_) odometry->set_command_delay(applied_delay_);
  *odometry->mutable_posture() = PostureToProto(vehicle_->odometry());
  Record(request);
  uplink_.Push(t, std::move(request), true);
  return true;
}

// After a broken link: the truck brakes to a stand, then reconnects (a
// resume, or a new docking). False when that failed (result_ says why).
bool TruckRun::Reconnect(std::uint64_t* tick) {
  ++result_.link_breaks;
  uplink_.Clear();
  downlink_.Clear();
  const VehicleCommand stop;
  command_ = stop;
  const int stand = static_cast<int>(std::lround(kStandStillSeconds / dt_));
  for (int k = 0; k < stand; ++k, ++*tick)
    for (int j = 0; j < substeps_; ++j) vehicle_->Step(stop, step_);
  const int restarts_before = stream_->restarts();
  const grpc::Status reconnected = stream_->Reconnect(&response_);
  if (!reconnected.ok()) {
    result_.status = reconnected;
    result_.reason = "reconnect failed: " + reconnected.error_message();
    result_.duration = static_cast<double>(*tick) * dt_;
    return false;
  }
  result_.streams.emplace_back();
  result_.streams.back().restarted = stream_->restarts() > restarts_before;
  Handle(response_);
  return true;
}

// Waits for the wall clock: real time, and the message rate limit.
void TruckRun::Pace(double t) {
  if (options_.max_message_rate > 0.0) paced_wall_ += sent_this_tick_ / options_.max_message_rate;
  const double wall_due = std::max(options_.realtime ? t + dt_ : 0.0, paced_wall_);
  if (wall_due > 0.0)
    std::this_thread::sleep_until(wall_start_ +
                                  std::chrono::duration_cast<std::chrono::nanoseconds>(
                                      std::chrono::duration<double>(wall_due)));
}

// The stream closed, the truck at rest, its pose against the true goal.
void TruckRun::Finish(std::uint64_t tick) {
  // The truck comes to rest before its pose is measured: a zero speed
  // command still rolls it on for the drive's lag.
  const VehicleCommand stop;
  for (int k = 0; k < 2000 && std::abs(vehicle_->speed()) > 1e-4; ++k) vehicle_->Step(stop, step_);
  if (options_.keep_trajectory) result_.trajectory.push_back(vehicle_->truth().pose());
  result_.network_lost = uplink_.lost() + downlink_.lost();
  result_.duration = static_cast<double>(tick) * dt_;
  stream_->CloseSend();
  result_.status = stream_->Finish();
  result_.resumes = stream_->resumes();
  result_.restarts = stream_->restarts();
  result_.stale_commands_dropped = stream_->stale_commands_dropped();
  const StatusOr<DockingGoal> goal = ComputeDockingGoal(options_.pallet, DockingGoalOptions{});
  if (goal.ok()) {
    const Pose2d relative = Compose(goal->entry.pose().Inverse(), vehicle_->truth().pose());
    result_.longitudinal_error = relative.x;
    result_.lateral_error = relative.y;
    result_.heading_error = relative.theta;
  }
}

SimulatedTruckResult TruckRun::Run() {
  if (!SetUp()) return result_;
  const v1::DockStart start = StartMessage();
  client::ResumeOptions resume = options_.resume;
  if (!options_.reconnect) resume.restart_when_unknown = false;
  result_.status = client::ResumableDockStream::Open(&client_, start, resume, &stream_, &response_);
  if (!result_.status.ok()) return result_;
  v1::DockRequest first;
  *first.mutable_start() = start;
  Record(first);
  wall_start_ = std::chrono::steady_clock::now();
  result_.streams.emplace_back();
  Handle(response_);
  const VehicleCommand stop;
  std::uint64_t tick = 0;
  for (;; ++tick) {
    const double t = static_cast<double>(tick) * dt_;
    if (t > options_.max_time) break;
    if (result_.final_state && IsFinal(*result_.final_state)) break;
    if (stream_over_ && downlink_.empty()) break;
    if (options_.keep_trajectory) result_.trajectory.push_back(vehicle_->truth().pose());
    sent_this_tick_ = 0;
    if (!stream_over_ && !QueueSensors(tick, t)) {
      stream_->CloseSend();
      stream_->Finish();
      return result_;
    }
    bool link_up = true;
    for (int k = 0; k < substeps_; ++k) {
      if (!(link_up = Exchange(t + k * step_))) break;
      vehicle_->Step(stream_over_ && downlink_.empty() ? stop : command_, step_);
    }
    if (!link_up) {
      if (!options_.reconnect) break;  // the stream is over
      if (!Reconnect(&tick)) return result_;
      continue;
    }
    Pace(t);
  }
  Finish(tick);
  return result_;
}

}  // namespace

SimulatedTruckResult RunSimulatedTruck(client::PalletdockClient& client,
                                       const SimulatedTruckOptions& options) {
  return TruckRun(client, options).Run();
}

}  // namespace palletdock::palletctl
