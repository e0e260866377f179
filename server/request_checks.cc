#include "server/request_checks.h"

namespace palletdock::server {

Status CheckScanLimits(const google::protobuf::RepeatedPtrField<v1::LaserScan>& scans,
                       const RequestLimits& limits, const std::string& field) {
  if (scans.size() > limits.max_scans_per_request)
    return Status::InvalidArgument(field + ": " + std::to_string(scans.size()) +
                                   " scans, more than the limit of " +
                                   std::to_string(limits.max_scans_per_request));
  for (int i = 0; i < scans.size(); ++i) {
    PALLETDOCK_RETURN_IF_ERROR(
        CheckBeamLimits(scans[i], limits, field + "[" + std::to_string(i) + "]"));
  }
  return Status::Ok();
}

Status CheckBeamLimits(const v1::LaserScan& scan, const RequestLimits& limits,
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

ImageLimits ImageLimitsOf(const RequestLimits& limits) {
  ImageLimits image;
  image.max_bytes = limits.max_image_bytes;
  image.max_pixels = limits.max_image_pixels;
  return image;
}

ClientModelLimits ClientModelLimitsOf(const RequestLimits& limits) {
  ClientModelLimits model;
  model.max_name_length = limits.max_model_name_length;
  model.max_blocks = limits.max_model_blocks;
  model.max_extent = limits.max_model_extent;
  model.max_distance_field_bytes = limits.max_distance_field_bytes;
  return model;
}

}  // namespace palletdock::server
