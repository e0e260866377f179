#include "server/request_limits.h"

namespace palletdock::server {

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

ScanLimits ScanLimitsOf(const RequestLimits& limits) {
  ScanLimits scans;
  scans.max_scans = limits.max_scans_per_request;
  scans.max_beams_per_scan = limits.max_beams_per_scan;
  return scans;
}

LocalizeCallLimits LocalizeCallLimitsOf(const RequestLimits& limits) {
  LocalizeCallLimits call;
  call.max_message_bytes = limits.max_message_bytes;
  call.max_monte_carlo_samples = limits.max_monte_carlo_samples;
  call.scans = ScanLimitsOf(limits);
  call.model = ClientModelLimitsOf(limits);
  call.image = ImageLimitsOf(limits);
  return call;
}

}  // namespace palletdock::server
