#ifndef PALLETDOCK_PROTO_CONVERT_VEHICLE_ADAPTER_H_
#define PALLETDOCK_PROTO_CONVERT_VEHICLE_ADAPTER_H_

#include <string>

#include "core/common/status.h"
#include "core/planning/vehicle_limits.h"
#include "core/planning/velocity_profile.h"
#include "palletdock/v1/palletdock_service.pb.h"

namespace palletdock {

// Overrides `limits` and `velocity` with the set fields of `vehicle`; every
// set field must be finite and positive (errors name "<field>.max_speed" etc.).
Status ApplyVehicleParameters(const v1::VehicleParameters& vehicle, const std::string& field,
                              VehicleLimits* limits, VelocityProfileOptions* velocity);

}  // namespace palletdock

#endif  // PALLETDOCK_PROTO_CONVERT_VEHICLE_ADAPTER_H_
