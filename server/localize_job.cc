#include "server/localize_job.h"

#include <cmath>
#include <opencv2/core.hpp>
#include <utility>

#include "core/localize/distance_field_cache.h"
#include "proto/convert/calibration_adapter.h"
#include "proto/convert/call_model.h"
#include "proto/convert/colour_model_adapter.h"
#include "proto/convert/image_decoding.h"
#include "proto/convert/localize_adapter.h"
#include "server/request_checks.h"

namespace palletdock::server {

StatusOr<LocalizeJob> PrepareLocalizeJob(const v1::LocalizeCall& call,
                                         const ServerOptions& options) {
  const size_t bytes = call.ByteSizeLong();
  if (bytes > static_cast<size_t>(options.limits.max_message_bytes))
    return Status::InvalidArgument("request: message of " + std::to_string(bytes) +
                                   " bytes, more than the limit of " +
                                   std::to_string(options.limits.max_message_bytes));
  PALLETDOCK_RETURN_IF_ERROR(
      CheckScanLimits(call.request().scans(), options.limits, "request.scans"));
  LocalizeJob job;
  job.options = options.localizer;
  if (call.has_seed()) job.options.seed = call.seed();
  if (call.has_range_sigma()) {
    if (!(std::isfinite(call.range_sigma()) && call.range_sigma() > 0.0))
      return Status::InvalidArgument("range_sigma: must be positive (metres)");
    job.options.range_sigma = call.range_sigma();
  }
  if (call.has_monte_carlo_samples()) {
    const int samples = call.monte_carlo_samples();
    if (samples < 2 || samples > options.limits.max_monte_carlo_samples)
      return Status::InvalidArgument("monte_carlo_samples: must be in [2, " +
                                     std::to_string(options.limits.max_monte_carlo_samples) + "]");
    job.options.uncertainty.monte_carlo = true;
    job.options.uncertainty.monte_carlo_samples = samples;
  }
  if (std::string error; !job.options.IsValid(&error))
    return Status::InvalidArgument("localizer options: " + error);

  StatusOr<CallModel> model =
      ModelOfCall(call.request().has_model() ? std::optional<std::string>(call.request().model())
                                             : std::nullopt,
                  call.has_model_definition() ? &call.model_definition() : nullptr,
                  ClientModelLimitsOf(options.limits), "request.model", "model_definition",
                  &options.site_models);
  if (!model.ok()) return model.status();
  job.model = std::move(model->model);
  job.model_name = std::move(model->name);
  job.client_model = model->client_model;

  StatusOr<LocalizeRequest> request = RequestFromProto(call.request());
  if (!request.ok()) return request.status().WithPrefix("request.");
  if (Status s = ValidateLocalizeRequest(*request); !s.ok()) return s.WithPrefix("request.");
  job.request = std::move(request).value();

  if (call.has_image() != call.has_calibration())
    return Status::InvalidArgument(call.has_image() ? "calibration: missing (needed with image)"
                                                    : "image: missing (needed with calibration)");
  if (call.has_colour_model() && !call.has_image())
    return Status::InvalidArgument("colour_model: given without image and calibration");
  if (call.has_image()) {
    ColourModel colour = options.colour_model;
    if (call.has_colour_model()) {
      StatusOr<ColourModel> sent = ColourModelFromProto(call.colour_model());
      if (!sent.ok()) return sent.status().WithPrefix("colour_model.");
      colour = std::move(sent).value();
    }
    StatusOr<CameraCalibration> calibration = CalibrationFromProto(call.calibration());
    if (!calibration.ok()) return calibration.status().WithPrefix("calibration.");
    job.image_limits = ImageLimitsOf(options.limits);
    StatusOr<int64_t> pixels = ImagePixels(call.image(), job.image_limits);
    if (!pixels.ok()) return pixels.status();
    job.image_pixels = *pixels;
    job.image = std::make_shared<const v1::Image>(call.image());
    job.calibration = std::move(calibration).value();
    job.colour_model = std::move(colour);
  }
  return job;
}

Status PrepareVision(LocalizeJob* job) {
  if (!job->image || job->vision_filter) return Status::Ok();
  StatusOr<cv::Mat> image = DecodeImage(*job->image, job->image_limits);
  if (!image.ok()) return image.status();
  StatusOr<std::shared_ptr<ColourPointFilter>> filter =
      ColourPointFilter::Create(*job->calibration, *image, job->colour_model, ColourFilterOptions(),
                                *job->model, job->request.prior, job->request.search);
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
  for (const LaserScan& scan : job.request.scans) beams += static_cast<double>(scan.ranges.size());
  const UncertaintyOptions& u = job.options.uncertainty;
  double units = beams * (1.0 + (u.monte_carlo ? u.monte_carlo_samples : 0));
  if (job.model && !DistanceFieldCached(*job.model)) {
    const double cells = static_cast<double>(DistanceFieldBytes(*job.model)) / (4 * sizeof(float));
    units += cells * static_cast<double>(job.model->segments().size()) / kFaceCellsPerBeam;
  }
  units += static_cast<double>(job.image_pixels) / kPixelsPerBeam;
  return units;
}

}  // namespace palletdock::server
