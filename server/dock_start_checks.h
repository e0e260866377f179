#ifndef PALLETDOCK_SERVER_DOCK_START_CHECKS_H_
#define PALLETDOCK_SERVER_DOCK_START_CHECKS_H_

#include <memory>
#include <optional>
#include <string>

#include "core/common/status.h"
#include "core/docking/docking_session.h"
#include "core/model/pallet_model.h"
#include "core/vision/camera_calibration.h"
#include "core/vision/colour_model.h"
#include "palletdock/v1/palletdock_service.pb.h"
#include "server/server_options.h"

namespace palletdock::server {

// What a Dock stream's start message says, validated: what the session
// needs, and what the server keeps beside it for the localizations.
struct DockStartParams {
  std::string truck_id;
  DockingSessionParams session;
  std::shared_ptr<const PalletModel> model;
  std::string model_name;
  bool client_model = false;  // from model_definition
  // The camera's, when the truck streams images.
  std::optional<CameraCalibration> calibration;
  // start.colour_model, else the server's configured model.
  std::shared_ptr<const ColourModel> colour_model;
};

// The start message checked and translated; errors name the field from the
// request's root ("start.pallet_prior.theta: missing").
StatusOr<DockStartParams> PrepareDockStart(const v1::DockStart& start,
                                           const ServerOptions& options);

// A truck id as a start or resume message gives it (`field`): present, at
// most 128 printable characters without spaces.
Status ValidateTruckId(const std::string& truck_id, const std::string& field);

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_DOCK_START_CHECKS_H_
