#ifndef PALLETDOCK_SERVER_REQUEST_CHECKS_H_
#define PALLETDOCK_SERVER_REQUEST_CHECKS_H_

#include <string>

#include "core/common/status.h"
#include "palletdock/v1/scan.pb.h"
#include "proto/convert/call_model.h"
#include "proto/convert/image_decoding.h"
#include "server/server_options.h"

namespace palletdock::server {

// Checks a scan list against the limits; `field` prefixes messages
// ("request.scans" gives "request.scans[3].ranges: ...").
Status CheckScanLimits(const google::protobuf::RepeatedPtrField<v1::LaserScan>& scans,
                       const RequestLimits& limits, const std::string& field);

// Checks one scan's beam count; `field` prefixes messages ("scan.ranges: ...").
Status CheckBeamLimits(const v1::LaserScan& scan, const RequestLimits& limits,
                       const std::string& field);

// The server's limits in the terms of the conversion library.
ImageLimits ImageLimitsOf(const RequestLimits& limits);
ClientModelLimits ClientModelLimitsOf(const RequestLimits& limits);

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_REQUEST_CHECKS_H_
