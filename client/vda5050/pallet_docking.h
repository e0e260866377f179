#ifndef PALLETDOCK_CLIENT_VDA5050_PALLET_DOCKING_H_
#define PALLETDOCK_CLIENT_VDA5050_PALLET_DOCKING_H_

#include <functional>
#include <string>

#include "client/lib/palletdock_client.h"
#include "client/lib/resumable_dock_stream.h"
#include "client/vda5050/pick_outcome.h"
#include "client/vda5050/vehicle.h"
#include "core/geometry/pose2d.h"

namespace palletdock::vda5050 {

struct PalletDockingOptions {
  // The Dock stream's truck id (the agent's serial number).
  std::string truck_id = "sim-1";
  // Scans averaged by the standing localization before docking.
  int localize_scans = 3;
  // A docking gives up after this long (truck time).
  double max_docking_time = 180.0;  // s
  // Seconds to wait for palletdockd's answers.
  double call_timeout = 30.0;
  client::ResumeOptions resume;
};

// What a localization or a docking found.
struct DockingReport {
  ActionOutcome outcome;
  bool pallet_seen = false;
  // The pallet on the map (as localized from where the truck stood) and,
  // after a docking, relative to the truck's control point.
  Pose2d pallet_on_map;
  Pose2d pallet_in_vehicle;
  std::string entry_face;
  double match_ratio = 0.0;
  int relocalizations = 0;
  int reconnects = 0;
};

// Localizes and docks a pallet with palletdockd and the vehicle: a standing
// localization (Localize, no prior: the localizer detects what is in front
// of the truck), then a Dock stream fed with the vehicle's scans and
// odometry, whose commands drive it. `control` is asked every cycle: kHold
// (a pause) stands the truck while the stream goes on (scans and odometry
// still flow, so the docking resumes from there; one the server ends during
// the pause starts over with a new localization after it); kStop
// (cancelOrder) brakes, cancels the stream and fails the step "cancelled".
class PalletDocking {
 public:
  PalletDocking(client::PalletdockClient* client, Vehicle* vehicle, PalletDockingOptions options)
      : client_(client), vehicle_(vehicle), options_(std::move(options)) {}

  // Localization only (detectObject).
  DockingReport Detect(const std::string& model, const std::function<Vehicle::Drive()>& control);
  // Localization and docking to the fork entry (pick, finePositioning).
  DockingReport Dock(const std::string& model, const std::function<Vehicle::Drive()>& control);

 private:
  enum class StreamEnd { kEnded, kPaused, kCancelled };
  DockingReport Localize(const std::string& model, const std::function<Vehicle::Drive()>& control,
                         v1::Pose2D* pallet_in_lidar);
  StreamEnd RunStream(const std::string& model, const v1::Pose2D& prior,
                      const std::function<Vehicle::Drive()>& control, DockingReport* report);
  void BrakeToStand();

  client::PalletdockClient* client_;
  Vehicle* vehicle_;
  const PalletDockingOptions options_;
};

}  // namespace palletdock::vda5050

#endif  // PALLETDOCK_CLIENT_VDA5050_PALLET_DOCKING_H_
