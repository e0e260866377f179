#include "proto/convert/scan_limits.h"

namespace palletdock {

Status CheckScanLimits(const google::protobuf::RepeatedPtrField<v1::LaserScan>& scans,
                       const ScanLimits& limits, const std::string& field) {
  if (scans.size() > limits.max_scans)
    return Status::InvalidArgument(field + ": " + std::to_string(scans.size()) +
                                   " scans, more than the limit of " +
                                   std::to_string(limits.max_scans));
  for (int i = 0; i < scans.size(); ++i) {
    Status beams = CheckBeamLimits(scans[i], limits, field + "[" + std::to_string(i) + "]");
    if (!beams.ok()) return beams;
  }
  return Status::Ok();
}

Status CheckBeamLimits(const v1::LaserScan& scan, const ScanLimits& limits,
                       const std::string& field) {
  if (scan.ranges_size() > limits.max_beams_per_scan)
    return Status::InvalidArgument(field + ".ranges: " + std::to_string(scan.ranges_size()) +
                                   " beams, more than the limit of " +
                                   std::to_string(limits.max_beams_per_scan));
  if (scan.intensities_size() > limits.max_beams_per_scan)
    return Status::InvalidArgument(field + ".intensities: more than the limit of " +
                                   std::to_string(limits.max_beams_per_scan) + " beams");
  return Status::Ok();
}

}  // namespace palletdock
