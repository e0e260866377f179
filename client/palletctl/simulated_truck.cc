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
#include "proto/convert/json_io.h"
#include "proto/convert/path_adapter.h"
#include "proto/convert/pose_adapter.h"
#include "proto/convert/scan_adapter.h"

namespace palletdock::palletctl {
namespace {

constexpr double kPhysicsStep = 0.005;  // s

std::string StateName(v1::DockState state) {
  switch (state) {
    case v1::DOCK_STATE_LOCALIZING:
      return "localizing";
    case v1::DOCK_STATE_FOLLOWING:
      return "following";
    case v1::DOCK_STATE_FINAL_APPROACH:
      return "final_approach";
    case v1::DOCK_STATE_DOCKED:
      return "docked";
    case v1::DOCK_STATE_ABORTED:
      return "aborted";
    default:
      return "unspecified";
  }
}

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

}  // namespace

SimulatedTruckResult RunSimulatedTruck(client::PalletdockClient& client,
                                       const SimulatedTruckOptions& options) {
  SimulatedTruckResult result;
  std::unique_ptr<VehicleModel> vehicle = MakeVehicle(options);
  const PalletModel model = *BuiltinModel("euro");
  Scene scene;
  scene.pallets.push_back({model, options.pallet});
  scene.boxes = options.boxes;
  ScannerSpec scanner = SickS3000();
  scanner.footprint_rays = options.footprint_rays;
  Rng scan_rng(Rng::Derive(options.seed, 7));
  std::optional<CameraRenderer> camera;
  SceneAppearance appearance;
  if (options.image_rate > 0.0) {
    StatusOr<CameraRenderer> renderer = CameraRenderer::Create(SimulatedForkliftCamera());
    if (!renderer.ok()) {
      result.status = grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                                   "simulated camera: " + renderer.status().message());
      return result;
    }
    camera.emplace(std::move(renderer).value());
    appearance = DrawAppearance(scene, Rng::Derive(options.seed, 11));
  }

  v1::DockStart start;
  start.set_truck_id(options.truck_id);
  start.set_model("euro");
  *start.mutable_pallet_prior() =
      PoseToProto({options.pallet.x + options.prior_position_error, options.pallet.y,
                   options.pallet.theta + options.prior_heading_error});
  *start.mutable_sensor_mounting() = PoseToProto({});
  // The drive's lag, as any truck knows its own: the server times the stop by it.
  start.mutable_vehicle()->set_stopping_lag(options.vehicle == VehicleKind::kForklift
                                                ? TricycleForkliftOptions{}.drive_lag
                                                : DifferentialDriveOptions{}.wheel_lag);
  if (camera) *start.mutable_calibration() = CalibrationToProto(camera->calibration());

  std::unique_ptr<client::ResumableDockStream> stream;
  v1::DockResponse response;
  client::ResumeOptions resume = options.resume;
  if (!options.reconnect) resume.restart_when_unknown = false;
  result.status = client::ResumableDockStream::Open(&client, start, resume, &stream, &response);
  if (!result.status.ok()) return result;
  auto record = [&](const v1::DockRequest& request) {
    if (options.record != nullptr)
      std::fprintf(options.record, "%s\n", MessageToJson(request).c_str());
  };
  {
    v1::DockRequest first;
    *first.mutable_start() = start;
    record(first);
  }

  const double dt = 1.0 / options.odometry_rate;
  const int scan_every =
      std::max(1, static_cast<int>(std::lround(options.odometry_rate / options.scan_rate)));
  const int image_every =
      options.image_rate > 0.0
          ? std::max(1, static_cast<int>(std::lround(options.odometry_rate / options.image_rate)))
          : 0;
  const int substeps = std::max(1, static_cast<int>(std::lround(dt / kPhysicsStep)));
  const double step = dt / substeps;
  const auto wall_start = std::chrono::steady_clock::now();
  double paced_wall = 0.0;  // s of wall time the messages sent so far may take
  result.streams.emplace_back();
  // The truck's true pose at each scan's stamp, for fit_errors.
  std::map<double, Pose2d> scan_truth;
  auto handle = [&](const v1::DockResponse& r) {
    if (options.observer) options.observer(r);
    if (r.has_state()) {
      result.final_state = StateName(r.state().state());
      result.reason = r.state().reason();
    } else if (r.has_localization()) {
      ++result.localizations;
      const auto truth = scan_truth.find(r.localization().scan_stamp());
      if (truth != scan_truth.end() && r.localization().result().accepted() &&
          r.localization().result().pallets_size() > 0) {
        const v1::Pose2D& p = r.localization().result().pallets(0).pose();
        const Pose2d seen = Compose(truth->second.Inverse(), options.pallet);
        const Pose2d error = Compose(seen.Inverse(), {p.x(), p.y(), p.theta()});
        result.fit_errors.push_back({r.localization().initial(), r.localization().applied(),
                                     error.x, error.y, error.theta});
      }
      if (!r.localization().initial() && r.localization().applied())
        ++result.relocalizations_applied;
      result.max_points_removed_by_vision =
          std::max(result.max_points_removed_by_vision,
                   r.localization().diagnostics().points_removed_by_filter());
    } else if (r.has_path()) {
      result.streams.back().paths.push_back(r.path_id());
    }
  };
  handle(response);

  // The emulated network (no delay and no loss by default): requests wait in
  // `uplink` until their delivery time on the truck's clock, the server's
  // answers in `downlink`. The server's own time counts as none on that
  // clock: after delivering an odometry update the truck waits (in wall
  // time) for its command, which then travels the downlink.
  DelayLine<v1::DockRequest> uplink(options.network, Rng::Derive(options.seed, 21));
  DelayLine<v1::DockResponse> downlink(options.network, Rng::Derive(options.seed, 22));
  VehicleCommand command;
  std::uint64_t applied_sequence = 0;
  bool any_applied = false;
  double applied_delay = 0.0;  // of the command in force, truck clock
  bool stream_over = false;    // the server ended the stream: no more sends
  int sent_this_tick = 0;
  // Delivers what is due at `now` both ways; false when the link went down.
  auto exchange = [&](double now) {
    while (!stream_over) {
      std::optional<std::pair<double, v1::DockRequest>> due = uplink.PopDue(now);
      if (!due) break;
      const v1::DockRequest& request = due->second;
      const auto sent = std::chrono::steady_clock::now();
      if (!stream->Send(request)) {
        if (!stream->link_broken()) {
          stream_over = true;
          break;
        }
        return false;
      }
      ++sent_this_tick;
      if (request.has_scan()) ++result.scans_sent;
      if (request.has_image()) ++result.images_sent;
      if (!request.has_odometry()) continue;
      ++result.odometry_sent;
      const std::uint64_t sequence = request.odometry().sequence();
      for (bool answered = false; !answered;) {
        if (!stream->Read(&response)) {
          if (!stream->link_broken()) {
            stream_over = true;
            break;
          }
          return false;
        }
        if (response.has_command() && response.command().sequence() == sequence) {
          answered = true;
          ++result.commands_received;
          if (options.commands_counter != nullptr) ++*options.commands_counter;
          result.command_latencies.push_back(
              std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count());
        }
        downlink.Push(due->first, response, response.has_command());
      }
    }
    while (std::optional<std::pair<double, v1::DockResponse>> due = downlink.PopDue(now)) {
      const v1::DockResponse& r = due->second;
      if (r.has_command() && (!any_applied || r.command().sequence() > applied_sequence)) {
        any_applied = true;
        applied_sequence = r.command().sequence();
        // Its odometry was stamped sequence * dt (the tick's time).
        applied_delay = std::max(0.0, now - static_cast<double>(applied_sequence) * dt);
        command.speed = r.command().speed();
        command.curvature = r.command().curvature();
        if (command.speed != 0.0) result.streams.back().driven_paths.insert(r.command().path_id());
      }
      handle(r);
    }
    return true;
  };

  std::uint64_t tick = 0;
  const VehicleCommand stop;
  for (;; ++tick) {
    const double t = static_cast<double>(tick) * dt;
    if (t > options.max_time) break;
    if (result.final_state == "docked" || result.final_state == "aborted") break;
    if (stream_over && downlink.empty()) break;
    sent_this_tick = 0;
    if (!stream_over) {
      if (tick % scan_every == 0) {
        const Posture truth = vehicle->truth();
        StatusOr<LidarSimulator> lidar = LidarSimulator::Create(scene, scanner, truth.pose());
        if (!lidar.ok()) {
          result.status = grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                                       "simulated LIDAR: " + lidar.status().message());
          stream->CloseSend();
          stream->Finish();
          return result;
        }
        v1::DockRequest request;
        *request.mutable_scan() = ScanToProto(lidar->Scan(scan_rng, t));
        scan_truth[request.scan().stamp()] = truth.pose();
        record(request);
        uplink.Push(t, std::move(request), true);
      }
      if (camera && tick % image_every == 0) {
        StatusOr<RenderedImage> image = camera->Render(SceneFrom(scene, vehicle->truth().pose()),
                                                       appearance, Lighting(), options.seed + tick);
        std::vector<unsigned char> png;
        if (image.ok() && cv::imencode(".png", image->bgr, png)) {
          v1::DockRequest request;
          request.mutable_image()->set_stamp(t);
          request.mutable_image()->mutable_image()->set_data(png.data(), png.size());
          uplink.Push(t, std::move(request), true);
        }
      }
      v1::DockRequest request;
      v1::Odometry* odometry = request.mutable_odometry();
      odometry->set_stamp(t);
      odometry->set_sequence(tick);
      if (any_applied) odometry->set_command_delay(applied_delay);
      *odometry->mutable_posture() = PostureToProto(vehicle->odometry());
      record(request);
      uplink.Push(t, std::move(request), true);
    }
    bool link_up = true;
    for (int k = 0; k < substeps; ++k) {
      if (!(link_up = exchange(t + k * step))) break;
      vehicle->Step(stream_over && downlink.empty() ? stop : command, step);
    }
    if (!link_up) {
      if (!options.reconnect) break;  // the stream is over
      ++result.link_breaks;
      uplink.Clear();
      downlink.Clear();
      command = stop;
      const int stand = static_cast<int>(std::lround(kStandStillSeconds / dt));
      for (int k = 0; k < stand; ++k, ++tick)
        for (int j = 0; j < substeps; ++j) vehicle->Step(stop, step);
      const int restarts_before = stream->restarts();
      const grpc::Status reconnected = stream->Reconnect(&response);
      if (!reconnected.ok()) {
        result.status = reconnected;
        result.reason = "reconnect failed: " + reconnected.error_message();
        result.duration = static_cast<double>(tick) * dt;
        return result;
      }
      result.streams.emplace_back();
      result.streams.back().restarted = stream->restarts() > restarts_before;
      handle(response);
      continue;
    }
    if (options.max_message_rate > 0.0) paced_wall += sent_this_tick / options.max_message_rate;
    const double wall_due = std::max(options.realtime ? t + dt : 0.0, paced_wall);
    if (wall_due > 0.0)
      std::this_thread::sleep_until(wall_start +
                                    std::chrono::duration_cast<std::chrono::nanoseconds>(
                                        std::chrono::duration<double>(wall_due)));
  }
  // The truck comes to rest before its pose is measured: a zero speed
  // command still rolls it on for the drive's lag.
  for (int k = 0; k < 2000 && std::abs(vehicle->speed()) > 1e-4; ++k) vehicle->Step(stop, step);
  result.network_lost = uplink.lost() + downlink.lost();
  result.duration = static_cast<double>(tick) * dt;
  stream->CloseSend();
  result.status = stream->Finish();
  result.resumes = stream->resumes();
  result.restarts = stream->restarts();
  result.stale_commands_dropped = stream->stale_commands_dropped();

  const StatusOr<DockingGoal> goal = ComputeDockingGoal(options.pallet, DockingGoalOptions{});
  if (goal.ok()) {
    const Pose2d relative = Compose(goal->entry.pose().Inverse(), vehicle->truth().pose());
    result.longitudinal_error = relative.x;
    result.lateral_error = relative.y;
    result.heading_error = relative.theta;
  }
  return result;
}

}  // namespace palletdock::palletctl
