#include "server/dock_start_checks.h"

#include <cctype>
#include <cmath>
#include <tuple>
#include <utility>

#include "core/docking/docking_session_options.h"
#include "proto/convert/calibration_adapter.h"
#include "proto/convert/call_model.h"
#include "proto/convert/colour_model_adapter.h"
#include "proto/convert/pose_adapter.h"
#include "proto/convert/vehicle_adapter.h"
#include "server/dock_message_checks.h"
#include "server/request_limits.h"

namespace palletdock::server {
namespace {

constexpr size_t kMaxTruckIdLength = 128;
constexpr double kMaxMountingOffset = 10.0;  // m from the truck's reference point

Status CheckMounting(const Pose2d& m) {
  for (const auto& [value, bound, field, unit] :
       {std::tuple{m.x, kMaxMountingOffset, "start.sensor_mounting.x", "m"},
        std::tuple{m.y, kMaxMountingOffset, "start.sensor_mounting.y", "m"},
        std::tuple{m.theta, 2.0 * M_PI, "start.sensor_mounting.theta", "rad"}})
    if (Status s = CheckBound(value, bound, field, unit); !s.ok()) return s;
  return Status::Ok();
}

}  // namespace

Status ValidateTruckId(const std::string& truck_id, const std::string& field) {
  if (truck_id.empty()) return Status::InvalidArgument(field + ": missing");
  if (truck_id.size() > kMaxTruckIdLength)
    return Status::InvalidArgument(field + ": longer than " + std::to_string(kMaxTruckIdLength) +
                                   " characters");
  for (char c : truck_id) {
    if (!std::isprint(static_cast<unsigned char>(c)) || c == ' ')
      return Status::InvalidArgument(field + ": printable characters without spaces only");
  }
  return Status::Ok();
}

StatusOr<DockStartParams> PrepareDockStart(const v1::DockStart& start,
                                           const ServerOptions& options) {
  DockStartParams params;
  params.truck_id = start.truck_id();
  PALLETDOCK_RETURN_IF_ERROR(ValidateTruckId(params.truck_id, "start.truck_id"));
  params.session.limits = options.docking.planner.limits;
  params.session.velocity = options.docking.controller.velocity;
  PALLETDOCK_RETURN_IF_ERROR(ApplyVehicleParameters(
      start.vehicle(), "start.vehicle", &params.session.limits, &params.session.velocity));
  // A docking aborted for want of a path names the limit where this
  // stream's value came from (docs/api.md), as PlanPath does.
  VehicleLimits& limits = params.session.limits;
  limits.max_curvature_name = start.vehicle().has_max_curvature()
                                  ? "the start's vehicle.max_curvature"
                                  : "the server's planner.max_curvature";
  limits.max_curvature_rate_name = start.vehicle().has_max_curvature_rate()
                                       ? "the start's vehicle.max_curvature_rate"
                                       : "the server's planner.max_curvature_rate";
  if (std::string error; !params.session.velocity.IsValid(&error))
    return Status::InvalidArgument("start.vehicle: " + error);
  if (start.vehicle().has_stopping_lag()) {
    // The range of config key docking.stopping_lag, spelt as docs/api.md
    // gives it ("in [0, 2] seconds").
    constexpr OptionRange kRange = DockingSessionOptions::kStoppingLagRange;
    const double lag = start.vehicle().stopping_lag();
    if (!kRange.Contains(lag))
      return Status::InvalidArgument("start.vehicle.stopping_lag: must be " +
                                     kRange.WithUnit("seconds").Text());
    params.session.stopping_lag = lag;
  }
  if (start.has_sensor_mounting()) {
    StatusOr<Pose2d> mounting = PoseFromProto(start.sensor_mounting());
    if (!mounting.ok()) return mounting.status().WithPrefix("start.sensor_mounting.");
    if (!mounting->IsFinite()) return Status::InvalidArgument("start.sensor_mounting: not finite");
    if (Status s = CheckMounting(*mounting); !s.ok()) return s;
    params.session.sensor_mounting = *mounting;
  }
  if (!start.has_pallet_prior()) return Status::InvalidArgument("start.pallet_prior: missing");
  StatusOr<Pose2d> prior = PoseFromProto(start.pallet_prior());
  if (!prior.ok()) return prior.status().WithPrefix("start.pallet_prior.");
  params.session.pallet_prior = *prior;
  if (start.search().has_radius()) params.session.search.radius = start.search().radius();
  if (start.search().has_angle()) params.session.search.angle = start.search().angle();
  // ValidateLocalizeRequest needs the scans, which come later: the prior and
  // the window are checked here, before any work, by the same rules (every
  // fix would otherwise fail on them and the stream sit in LOCALIZING).
  // (Checked apart, so that each error gets its own field's prefix.)
  if (Status s = ValidatePriorAndSearch(params.session.pallet_prior, SearchWindow{}); !s.ok())
    return s.WithPrefix("start.pallet_");
  if (Status s = ValidatePriorAndSearch(std::nullopt, params.session.search); !s.ok())
    return s.WithPrefix("start.");
  StatusOr<CallModel> model =
      ModelOfCall(start.has_model() ? std::optional<std::string>(start.model()) : std::nullopt,
                  start.has_model_definition() ? &start.model_definition() : nullptr,
                  ClientModelLimitsOf(options.limits), "start.model", "start.model_definition",
                  &options.site_models);
  if (!model.ok()) return model.status();
  params.model = std::move(model->model);
  params.model_name = std::move(model->name);
  params.client_model = model->client_model;
  if (start.has_calibration()) {
    StatusOr<CameraCalibration> calibration = CalibrationFromProto(start.calibration());
    if (!calibration.ok()) return calibration.status().WithPrefix("start.calibration.");
    // The images of the stream will be this size: refused now if one
    // decoded image could not be kept.
    const int64_t pixels =
        static_cast<int64_t>(calibration->image_width) * calibration->image_height;
    if (pixels > options.limits.max_image_pixels)
      return Status::InvalidArgument("start.calibration.image_width: " + std::to_string(pixels) +
                                     " pixels per image, more than limits.max_image_pixels = " +
                                     std::to_string(options.limits.max_image_pixels));
    if (DecodedImageBytes(*calibration) > options.limits.max_session_image_bytes)
      return Status::InvalidArgument("start.calibration.image_width: a decoded image takes " +
                                     std::to_string(DecodedImageBytes(*calibration)) +
                                     " bytes, more than limits.max_session_image_bytes = " +
                                     std::to_string(options.limits.max_session_image_bytes));
    params.calibration = std::move(calibration).value();
  }
  if (start.has_colour_model()) {
    if (!start.has_calibration())
      return Status::InvalidArgument("start.colour_model: given without start.calibration");
    StatusOr<ColourModel> colour = ColourModelFromProto(start.colour_model());
    if (!colour.ok()) return colour.status().WithPrefix("start.colour_model.");
    params.colour_model = std::make_shared<const ColourModel>(std::move(colour).value());
  } else {
    params.colour_model = std::make_shared<const ColourModel>(options.colour_model);
  }
  return params;
}

}  // namespace palletdock::server
