#include "proto/convert/localize_call.h"

#include <cmath>
#include <utility>

#include "proto/convert/calibration_adapter.h"
#include "proto/convert/colour_model_adapter.h"
#include "proto/convert/localize_adapter.h"

namespace palletdock {
namespace {

// The call's camera parts as the proto gives them: an image and its
// calibration together or neither, a colour model only with them.
struct CallCamera {
  std::shared_ptr<const v1::Image> image;  // null without an image
  std::optional<CameraCalibration> calibration;
  ColourModel colour_model;
  int64_t pixels = 0;
};

StatusOr<CallCamera> CameraOfCall(const v1::LocalizeCall& call, const ImageLimits& limits,
                                  const ColourModel& default_colour) {
  if (call.has_image() != call.has_calibration())
    return Status::InvalidArgument(call.has_image() ? "calibration: missing (needed with image)"
                                                    : "image: missing (needed with calibration)");
  if (call.has_colour_model() && !call.has_image())
    return Status::InvalidArgument("colour_model: given without image and calibration");
  CallCamera camera;
  if (!call.has_image()) return camera;
  camera.colour_model = default_colour;
  if (call.has_colour_model()) {
    StatusOr<ColourModel> sent = ColourModelFromProto(call.colour_model());
    if (!sent.ok()) return sent.status().WithPrefix("colour_model.");
    camera.colour_model = std::move(sent).value();
  }
  StatusOr<CameraCalibration> calibration = CalibrationFromProto(call.calibration());
  if (!calibration.ok()) return calibration.status().WithPrefix("calibration.");
  StatusOr<int64_t> pixels = ImagePixels(call.image(), limits);
  if (!pixels.ok()) return pixels.status();
  camera.pixels = *pixels;
  camera.image = std::make_shared<const v1::Image>(call.image());
  camera.calibration = std::move(calibration).value();
  return camera;
}

// The defaults with what the call sets of the options.
StatusOr<LocalizerOptions> OptionsOfCall(const v1::LocalizeCall& call,
                                         const LocalizeCallLimits& limits,
                                         const LocalizerOptions& defaults) {
  LocalizerOptions options = defaults;
  if (call.has_seed()) options.seed = call.seed();
  if (call.has_range_sigma()) {
    if (!LocalizerOptions::kRangeSigmaRange.Contains(call.range_sigma()))
      return Status::InvalidArgument("range_sigma: must be positive (metres)");
    options.range_sigma = call.range_sigma();
  }
  if (call.has_monte_carlo_samples()) {
    const int samples = call.monte_carlo_samples();
    if (samples < 2 || samples > limits.max_monte_carlo_samples)
      return Status::InvalidArgument("monte_carlo_samples: must be in [2, " +
                                     std::to_string(limits.max_monte_carlo_samples) + "]");
    options.uncertainty.monte_carlo = true;
    options.uncertainty.monte_carlo_samples = samples;
  }
  return options;
}

}  // namespace

StatusOr<LocalizeJob> LocalizeJobFromCall(const v1::LocalizeCall& call,
                                          const LocalizeCallLimits& limits,
                                          const LocalizeCallDefaults& defaults) {
  // The message first, before anything is translated: its size and counts.
  const size_t bytes = call.ByteSizeLong();
  if (bytes > static_cast<size_t>(limits.max_message_bytes))
    return Status::InvalidArgument("request: message of " + std::to_string(bytes) +
                                   " bytes, more than the limit of " +
                                   std::to_string(limits.max_message_bytes));
  Status counts = CheckScanLimits(call.request().scans(), limits.scans, "request.scans");
  if (!counts.ok()) return counts;
  StatusOr<LocalizerOptions> options = OptionsOfCall(call, limits, defaults.localizer);
  if (!options.ok()) return options.status();
  // Its fields as the proto gives them.
  StatusOr<LocalizeRequest> request = RequestFromProto(call.request());
  if (!request.ok()) return request.status().WithPrefix("request.");
  StatusOr<CallCamera> camera = CameraOfCall(call, limits.image, defaults.colour_model);
  if (!camera.ok()) return camera.status();
  // Then the values in core's terms, each checked once, here.
  StatusOr<CallModel> model =
      ModelOfCall(call.request().has_model() ? std::optional<std::string>(call.request().model())
                                             : std::nullopt,
                  call.has_model_definition() ? &call.model_definition() : nullptr, limits.model,
                  "request.model", "model_definition", defaults.site_models);
  if (!model.ok()) return model.status();
  StatusOr<ValidatedLocalizeRequest> checked =
      ValidatedLocalizeRequest::Check(std::move(request).value());
  if (!checked.ok()) return checked.status().WithPrefix("request.");
  Localizer localizer(*options);
  if (Status valid = localizer.options_status(); !valid.ok()) return valid;

  LocalizeJob job(std::move(checked).value());
  job.model = std::move(model->model);
  job.model_name = std::move(model->name);
  job.client_model = model->client_model;
  job.localizer = std::move(localizer);
  job.image = std::move(camera->image);
  job.calibration = std::move(camera->calibration);
  job.colour_model = std::move(camera->colour_model);
  job.image_limits = limits.image;
  job.image_pixels = camera->pixels;
  return job;
}

}  // namespace palletdock
