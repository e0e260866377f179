#ifndef PALLETDOCK_CLIENT_PALLETCTL_SIMULATED_TRUCK_H_
#define PALLETDOCK_CLIENT_PALLETCTL_SIMULATED_TRUCK_H_

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "client/lib/palletdock_client.h"
#include "client/lib/resumable_dock_stream.h"
#include "client/palletctl/network_emulation.h"
#include "core/geometry/pose2d.h"
#include "core/model/pallet_model.h"
#include "core/planning/docking_state.h"
#include "core/sim/docking_simulation.h"
#include "core/sim/scene.h"

namespace palletdock::palletctl {

// A simulated truck docking through a live Dock stream: a vehicle model of
// the planning issue drives, the LIDAR simulator scans the pallet from the
// truck's true pose, and the server's commands steer it.
struct SimulatedTruckOptions {
  std::string truck_id = "sim-1";
  // The pallet in the scene (unset: euro). A built-in one is named in the
  // start message; any other (a model file's) is sent as model_definition.
  std::optional<PalletModel> model;
  VehicleKind vehicle = VehicleKind::kForklift;
  // True pallet pose in the frame of the truck's start (the LIDAR sits at
  // the control point, looking along x).
  Pose2d pallet = {3.0, 0.4, 0.15};
  // The prior sent in the start message is the truth moved by these.
  double prior_position_error = 0.10;  // m, along x
  double prior_heading_error = 0.05;   // rad
  double scan_rate = 25.0;             // Hz
  double odometry_rate = 50.0;         // Hz; one command per update
  // Pace the truck to the wall clock; otherwise each update waits only for
  // its command (lockstep, as fast as the server answers).
  bool realtime = false;
  // At most this many requests per second of wall time (0: unpaced), so
  // that an accelerated run stays within the server's per-truck
  // rate_limits.stream_messages.
  double max_message_rate = 0.0;
  // Latency, jitter and loss of an emulated network between the truck and
  // the server, on the truck's clock (none by default). Loss drops scans,
  // images, odometry updates and commands, never the rest.
  NetworkEmulationOptions network;
  double max_time = 120.0;  // s of truck time
  // Rays traced across each beam's footprint (the simulator's 2 to 64): 2 is
  // much cheaper, for load tests.
  int footprint_rays = 7;
  std::uint64_t seed = 1;
  // When set, every request sent is appended here as one JSON line (a log
  // `palletctl dock --replay` replays).
  std::FILE* record = nullptr;
  // When set, incremented for every command received (progress of a load test).
  std::atomic<long>* commands_counter = nullptr;
  // Boxes standing in the scene besides the pallet (truck-start frame).
  std::vector<SceneBox> boxes;
  // Stream the simulated forklift camera's images (rendered from the true
  // pose) at this rate with its calibration, so that the server's
  // localizations use the vision filter; 0: no camera.
  double image_rate = 0.0;  // Hz
  // After a broken stream: reconnect and resume, or start over when the
  // server no longer knows the session (the client library's policy);
  // false ends the run at the first break.
  bool reconnect = true;
  client::ResumeOptions resume;
  // When set, called with every response the truck reads (after the
  // client library's stale-path filter).
  std::function<void(const v1::DockResponse&)> observer;
  // Keep the true pose of every odometry tick (SimulatedTruckResult::trajectory).
  bool keep_trajectory = false;

  bool IsValid(std::string* error) const;
};

struct SimulatedTruckResult {
  grpc::Status status;      // of the stream
  // The last state the server sent (none if none came), and, once it
  // ended, why as a code; `reason` says it for people.
  std::optional<DockingState> final_state;
  DockEndCause cause = DockEndCause::kNone;
  std::string reason;
  bool docked() const { return final_state == DockingState::kDocked; }
  // DockingStateName of final_state, "" when none came.
  std::string final_state_name() const { return final_state ? DockingStateName(*final_state) : ""; }
  // True final posture against the docking goal of the true pallet (the
  // server's default standoff), in the goal's frame.
  double longitudinal_error = 0.0;
  double lateral_error = 0.0;
  double heading_error = 0.0;
  double duration = 0.0;  // s of truck time
  int scans_sent = 0;
  int odometry_sent = 0;
  int commands_received = 0;
  int localizations = 0;  // initial and re-localizations received
  int relocalizations_applied = 0;
  // Each accepted localization's pallet against the truth seen from the
  // truck's true pose at the scan's stamp, in the pallet's frame: along its
  // axis (x, positive into the pallet), across it, and heading.
  struct FitError {
    bool initial = false;
    bool applied = false;
    double along = 0.0, across = 0.0, heading = 0.0;
  };
  std::vector<FitError> fit_errors;
  // Wall time from sending each odometry update to receiving its command.
  std::vector<double> command_latencies;
  int images_sent = 0;
  // Most points the vision filter removed in one localization.
  int max_points_removed_by_vision = 0;
  long network_lost = 0;  // messages the emulated network lost
  int link_breaks = 0;
  int resumes = 0;
  int restarts = 0;  // new dockings after the server forgot the session
  long stale_commands_dropped = 0;
  // One per stream the docking used (the first, then one per reconnect):
  // the paths announced on it, and the paths of the commands the truck
  // drove by (speed != 0) while on it.
  struct StreamRecord {
    bool restarted = false;
    std::vector<std::uint64_t> paths;
    std::set<std::uint64_t> driven_paths;
  };
  std::vector<StreamRecord> streams;
  // The truck's true pose at every odometry tick and at rest, in its start
  // frame (with options.keep_trajectory).
  std::vector<Pose2d> trajectory;
};

// Runs one docking to its end (docked, aborted, stream failure or max_time).
SimulatedTruckResult RunSimulatedTruck(client::PalletdockClient& client,
                                       const SimulatedTruckOptions& options);

}  // namespace palletdock::palletctl

#endif  // PALLETDOCK_CLIENT_PALLETCTL_SIMULATED_TRUCK_H_
