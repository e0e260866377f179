#ifndef PALLETDOCK_PROTO_CONVERT_SCAN_LIMITS_H_
#define PALLETDOCK_PROTO_CONVERT_SCAN_LIMITS_H_

#include <string>

#include "core/common/status.h"
#include "palletdock/v1/scan.pb.h"

namespace palletdock {

// How many scans one call and beams one scan may send (a server's
// limits.max_scans_per_request and limits.max_beams_per_scan). Checked on the
// message, before any scan is translated.
struct ScanLimits {
  int max_scans = 0;
  int max_beams_per_scan = 0;
};

// Checks a scan list against the limits; `field` prefixes messages
// ("request.scans" gives "request.scans[3].ranges: ...").
Status CheckScanLimits(const google::protobuf::RepeatedPtrField<v1::LaserScan>& scans,
                       const ScanLimits& limits, const std::string& field);

// Checks one scan's beam count; `field` prefixes messages ("scan.ranges: ...").
Status CheckBeamLimits(const v1::LaserScan& scan, const ScanLimits& limits,
                       const std::string& field);

}  // namespace palletdock

#endif  // PALLETDOCK_PROTO_CONVERT_SCAN_LIMITS_H_
