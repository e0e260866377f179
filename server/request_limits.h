#ifndef PALLETDOCK_SERVER_REQUEST_LIMITS_H_
#define PALLETDOCK_SERVER_REQUEST_LIMITS_H_

#include "proto/convert/call_model.h"
#include "proto/convert/image_decoding.h"
#include "proto/convert/localize_call.h"
#include "proto/convert/scan_limits.h"
#include "server/server_options.h"

namespace palletdock::server {

// The server's limits (limits.*) in the terms of the conversion library,
// which checks every call against them where it enters.
ImageLimits ImageLimitsOf(const RequestLimits& limits);
ClientModelLimits ClientModelLimitsOf(const RequestLimits& limits);
ScanLimits ScanLimitsOf(const RequestLimits& limits);
LocalizeCallLimits LocalizeCallLimitsOf(const RequestLimits& limits);

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_REQUEST_LIMITS_H_
