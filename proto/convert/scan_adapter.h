#ifndef PALLETDOCK_PROTO_CONVERT_SCAN_ADAPTER_H_
#define PALLETDOCK_PROTO_CONVERT_SCAN_ADAPTER_H_

#include "core/common/status.h"
#include "core/scan/laser_scan.h"
#include "palletdock/v1/scan.pb.h"

namespace palletdock {

// The beam geometry fields (angle_min, angle_increment, range_min,
// range_max) must be present: a missing one would otherwise read as 0 and
// give a scan at the wrong angles. Values are checked by core's ValidateScan;
// the fields of a whole ROS sensor_msgs/LaserScan are checked here: angle_max
// against angle_min + (n-1) angle_increment (within one increment),
// time_increment and scan_time finite, the header's stamp (ROS 1 or ROS 2
// spelling) well formed and in agreement with `stamp`; it becomes the scan's
// stamp.
// Errors name the field unprefixed; callers add "scans[i]".
StatusOr<LaserScan> ScanFromProto(const v1::LaserScan& scan);

v1::LaserScan ScanToProto(const LaserScan& scan);

}  // namespace palletdock

#endif  // PALLETDOCK_PROTO_CONVERT_SCAN_ADAPTER_H_
