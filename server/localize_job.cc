#include "server/localize_job.h"

#include <opencv2/core.hpp>
#include <utility>

#include "core/localize/distance_field_cache.h"
#include "proto/convert/image_decoding.h"
#include "server/request_limits.h"

namespace palletdock::server {

StatusOr<LocalizeJob> PrepareLocalizeJob(const v1::LocalizeCall& call,
                                         const ServerOptions& options) {
  LocalizeCallDefaults defaults;
  defaults.localizer = options.localizer;
  defaults.colour_model = options.colour_model;
  defaults.site_models = &options.site_models;
  return LocalizeJobFromCall(call, LocalizeCallLimitsOf(options.limits), defaults);
}

Status PrepareVision(LocalizeJob* job) {
  if (!job->image || job->vision_filter) return Status::Ok();
  StatusOr<cv::Mat> image = DecodeImage(*job->image, job->image_limits);
  if (!image.ok()) return image.status();
  StatusOr<std::shared_ptr<ColourPointFilter>> filter =
      ColourPointFilter::Create(*job->calibration, *image, job->colour_model, ColourFilterOptions(),
                                *job->model, job->request->prior, job->request->search);
  if (!filter.ok()) return filter.status();
  job->vision_filter = std::move(filter).value();
  job->image.reset();  // the encoded bytes are not needed any more
  return Status::Ok();
}

double LocalizeWorkUnits(const LocalizeJob& job) {
  // Measured (release build, this repository's 2-core VM): a search costs
  // ~2 us per beam of its scans, a distance-field build ~15 ns per cell and
  // face, so one beam evaluation is worth ~100 cell-face distances.
  constexpr double kFaceCellsPerBeam = 100.0;
  // Decoding a PNG or JPEG takes 30-70 ns per pixel here (4096 x 4096: 0.5
  // to 1.2 s, measured with OpenCV's imdecode), the colour filter's pass
  // over the whole image a little more: ~50 pixels per beam evaluation.
  constexpr double kPixelsPerBeam = 50.0;
  double beams = 0.0;
  for (const LaserScan& scan : job.request->scans) beams += static_cast<double>(scan.ranges.size());
  const UncertaintyOptions& u = job.localizer.options().uncertainty;
  double units = beams * (1.0 + (u.monte_carlo ? u.monte_carlo_samples : 0));
  if (job.model && !DistanceFieldCached(*job.model)) {
    const double cells = static_cast<double>(DistanceFieldBytes(*job.model)) / (4 * sizeof(float));
    units += cells * static_cast<double>(job.model->segments().size()) / kFaceCellsPerBeam;
  }
  units += static_cast<double>(job.image_pixels) / kPixelsPerBeam;
  return units;
}

}  // namespace palletdock::server
