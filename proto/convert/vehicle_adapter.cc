#include "proto/convert/vehicle_adapter.h"

#include <cmath>

namespace palletdock {

Status ApplyVehicleParameters(const v1::VehicleParameters& vehicle, const std::string& field,
                              VehicleLimits* limits, VelocityProfileOptions* velocity) {
  auto take = [&](bool has, double value, const char* name, double* out) -> Status {
    if (!has) return Status::Ok();
    if (!(std::isfinite(value) && value > 0.0))
      return Status::InvalidArgument(field + "." + name + ": must be positive");
    *out = value;
    return Status::Ok();
  };
  for (Status s : {
           take(vehicle.has_max_curvature(), vehicle.max_curvature(), "max_curvature",
                &limits->max_curvature),
           take(vehicle.has_max_curvature_rate(), vehicle.max_curvature_rate(),
                "max_curvature_rate", &limits->max_curvature_rate),
           take(vehicle.has_max_speed(), vehicle.max_speed(), "max_speed", &velocity->max_speed),
           take(vehicle.has_max_acceleration(), vehicle.max_acceleration(), "max_acceleration",
                &velocity->max_acceleration),
           take(vehicle.has_max_deceleration(), vehicle.max_deceleration(), "max_deceleration",
                &velocity->max_deceleration),
           take(vehicle.has_max_lateral_acceleration(), vehicle.max_lateral_acceleration(),
                "max_lateral_acceleration", &velocity->max_lateral_acceleration),
           take(vehicle.has_approach_speed(), vehicle.approach_speed(), "approach_speed",
                &velocity->approach_speed),
       }) {
    if (!s.ok()) return s;
  }
  return Status::Ok();
}

}  // namespace palletdock
