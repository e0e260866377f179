#include "server/localize_handler.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <utility>

#include "core/localize/distance_field_cache.h"
#include "core/model/builtin_models.h"
#include "core/vision/colour_model.h"
#include "core/vision/colour_point_filter.h"
#include "core/vision/vision_localization.h"
#include "server/adapters/calibration_adapter.h"
#include "server/adapters/colour_model_adapter.h"
#include "server/adapters/encoded_image_size.h"
#include "server/adapters/localize_adapter.h"
#include "server/adapters/model_adapter.h"
#include "server/grpc_status.h"
#include "server/log.h"
#include "server/pool_call.h"
#include "server/unary_done.h"

namespace palletdock::server {
namespace {

// The status of a localization that ran (`result` empty when its call was
// cancelled before it started), with `reply` and the log filled on success.
grpc::Status LocalizeAnswer(const std::optional<StatusOr<LocalizeResult>>& result, bool cancelled,
                            std::chrono::system_clock::time_point deadline, double queue_seconds,
                            v1::LocalizeReply* reply, LogFields* log) {
  if (cancelled || !result) return CancellationStatus(deadline);
  if (!result->ok()) return ToGrpcStatus(result->status());
  const LocalizeResult& r = **result;
  log->emplace_back("outcome", r.accepted ? "accepted" : "rejected");
  if (!r.accepted) log->emplace_back("reason", r.reason);
  log->emplace_back("queue_ms", Millis(queue_seconds));

  *reply->mutable_result() = ResultToProto("", r);
  reply->mutable_result()->clear_file();
  v1::LocalizeDiagnostics* d = reply->mutable_diagnostics();
  d->set_beams(r.diagnostics.beams);
  d->set_scans(r.diagnostics.scans);
  d->set_points(r.diagnostics.points);
  d->set_points_removed_by_filter(r.diagnostics.points_removed_by_filter);
  d->set_points_in_region(r.diagnostics.points_in_region);
  d->set_attempts(r.diagnostics.attempts);
  d->set_generations(r.diagnostics.generations);
  d->set_energy_evaluations(r.diagnostics.energy_evaluations);
  d->set_candidates_tested(r.diagnostics.candidates_tested);
  d->set_localize_seconds(r.diagnostics.elapsed_seconds);
  d->set_queue_seconds(queue_seconds);
  d->set_vision(FilterUseName(r.diagnostics.filter_use));
  d->set_vision_fallback_reason(r.diagnostics.filter_fallback_reason);
  return grpc::Status::OK;
}

}  // namespace

StatusOr<cv::Mat> DecodeImage(const v1::Image& image, const RequestLimits& limits) {
  const std::string& data = image.data();
  if (data.empty()) return Status::InvalidArgument("image.data: empty");
  if (data.size() > static_cast<size_t>(limits.max_image_bytes))
    return Status::InvalidArgument("image.data: " + std::to_string(data.size()) +
                                   " bytes, more than the limit of " +
                                   std::to_string(limits.max_image_bytes));
  const std::string& encoding = image.encoding();
  cv::Mat bgr;
  if (encoding.empty()) {
    // imdecode allocates the whole image before reading the pixels, so the
    // size the header states is checked first: a 62 KB PNG of zeros claiming
    // 8000 x 8000 took 250 MB and 2 s before the check on the result.
    StatusOr<ImageSize> size = EncodedImageSize(data);
    if (!size.ok()) return size.status().WithContext("image.data");
    // Divided, not multiplied: two 32-bit PNG dimensions overflow a product.
    if (size->width > limits.max_image_pixels / size->height)
      return Status::InvalidArgument(
          "image.data: " + std::to_string(size->width) + " x " + std::to_string(size->height) +
          " pixels, more than the limit of " + std::to_string(limits.max_image_pixels));
    const cv::Mat bytes(1, static_cast<int>(data.size()), CV_8UC1, const_cast<char*>(data.data()));
    bgr = cv::imdecode(bytes, cv::IMREAD_COLOR);
    if (bgr.empty()) return Status::InvalidArgument("image.data: not a PNG or JPEG image");
  } else {
    const int channels = encoding == "mono8"                          ? 1
                         : (encoding == "bgr8" || encoding == "rgb8") ? 3
                                                                      : 0;
    if (channels == 0)
      return Status::InvalidArgument("image.encoding: '" + encoding +
                                     "' is not \"\", bgr8, rgb8 or mono8");
    if (image.width() <= 0 || image.height() <= 0)
      return Status::InvalidArgument("image.width: raw pixels need a positive width and height");
    if (static_cast<long long>(image.width()) * image.height() > limits.max_image_pixels)
      return Status::InvalidArgument("image.width: more pixels than the limit of " +
                                     std::to_string(limits.max_image_pixels));
    if (data.size() != static_cast<size_t>(image.width()) * image.height() * channels)
      return Status::InvalidArgument("image.data: " + std::to_string(data.size()) +
                                     " bytes, expected width x height x " +
                                     std::to_string(channels));
    const cv::Mat raw(image.height(), image.width(), channels == 1 ? CV_8UC1 : CV_8UC3,
                      const_cast<char*>(data.data()));
    if (encoding == "mono8") cv::cvtColor(raw, bgr, cv::COLOR_GRAY2BGR);
    if (encoding == "rgb8") cv::cvtColor(raw, bgr, cv::COLOR_RGB2BGR);
    if (encoding == "bgr8") bgr = raw.clone();
  }
  if (static_cast<long long>(bgr.cols) * bgr.rows > limits.max_image_pixels)
    return Status::InvalidArgument("image.data: more pixels than the limit of " +
                                   std::to_string(limits.max_image_pixels));
  return bgr;
}

StatusOr<std::shared_ptr<const PalletModel>> ClientModel(const v1::PalletModel& model,
                                                         const RequestLimits& limits,
                                                         const std::string& field) {
  if (model.name().size() > static_cast<size_t>(limits.max_model_name_length))
    return Status::InvalidArgument(field + ".name: " + std::to_string(model.name().size()) +
                                   " characters, more than the limit of " +
                                   std::to_string(limits.max_model_name_length));
  if (model.blocks_size() > limits.max_model_blocks)
    return Status::InvalidArgument(field + ".blocks: " + std::to_string(model.blocks_size()) +
                                   " blocks, more than the limit of " +
                                   std::to_string(limits.max_model_blocks) +
                                   " (limits.max_model_blocks)");
  StatusOr<PalletModel> built = ModelFromProto(model);
  if (!built.ok()) return built.status().WithPrefix(field + ".");
  char extent[96];
  std::snprintf(extent, sizeof(extent), "%.3f x %.3f m", built->Depth(), built->Width());
  char limit[32];
  std::snprintf(limit, sizeof(limit), "%g", limits.max_model_extent);
  if (built->Depth() > limits.max_model_extent || built->Width() > limits.max_model_extent)
    return Status::InvalidArgument(field + ".blocks: the model spans " + extent +
                                   ", more than the limit of " + limit +
                                   " m (limits.max_model_extent)");
  const size_t field_bytes = DistanceFieldBytes(*built);
  if (field_bytes > static_cast<size_t>(limits.max_distance_field_bytes))
    return Status::InvalidArgument(field + ".blocks: the model's distance field needs " +
                                   std::to_string(field_bytes) + " bytes, more than the limit of " +
                                   std::to_string(limits.max_distance_field_bytes) +
                                   " (limits.max_distance_field_bytes)");
  return std::make_shared<const PalletModel>(std::move(built).value());
}

std::string ModelLabel(const std::string& model_name, bool client_model) {
  return client_model ? "model_definition" : model_name;
}

Status CheckScanLimits(const google::protobuf::RepeatedPtrField<v1::LaserScan>& scans,
                       const RequestLimits& limits, const std::string& field) {
  if (scans.size() > limits.max_scans_per_request)
    return Status::InvalidArgument(field + ": " + std::to_string(scans.size()) +
                                   " scans, more than the limit of " +
                                   std::to_string(limits.max_scans_per_request));
  for (int i = 0; i < scans.size(); ++i) {
    if (Status s = CheckBeamLimits(scans[i], limits, field + "[" + std::to_string(i) + "]");
        !s.ok())
      return s;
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

StatusOr<LocalizeJob> PrepareLocalizeJob(const v1::LocalizeCall& call,
                                         const ServerOptions& options) {
  const size_t bytes = call.ByteSizeLong();
  if (bytes > static_cast<size_t>(options.limits.max_message_bytes))
    return Status::InvalidArgument("request: message of " + std::to_string(bytes) +
                                   " bytes, more than the limit of " +
                                   std::to_string(options.limits.max_message_bytes));
  if (Status s = CheckScanLimits(call.request().scans(), options.limits, "request.scans"); !s.ok())
    return s;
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

  if (call.has_model_definition()) {
    if (call.request().has_model())
      return Status::InvalidArgument(
          "request.model: give either request.model (a built-in name) or model_definition, not "
          "both");
    StatusOr<std::shared_ptr<const PalletModel>> model =
        ClientModel(call.model_definition(), options.limits, "model_definition");
    if (!model.ok()) return model.status();
    job.model = std::move(model).value();
    job.model_name = job.model->name();
    job.client_model = true;
  } else {
    job.model_name = call.request().has_model() ? call.request().model() : "euro";
    StatusOr<PalletModel> model = BuiltinModel(job.model_name);
    if (!model.ok()) {
      std::string names;
      for (const std::string& n : BuiltinModelNames()) names += (names.empty() ? "" : ", ") + n;
      return Status::InvalidArgument("request.model: '" + CappedText(job.model_name, 64) +
                                     "' is not a built-in model (" + names +
                                     "); send other models as model_definition");
    }
    job.model = std::make_shared<const PalletModel>(std::move(model).value());
  }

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
    StatusOr<cv::Mat> image = DecodeImage(call.image(), options.limits);
    if (!image.ok()) return image.status();
    StatusOr<std::shared_ptr<ColourPointFilter>> filter =
        ColourPointFilter::Create(*calibration, *image, colour, ColourFilterOptions(), *job.model,
                                  job.request.prior, job.request.search);
    if (!filter.ok()) return filter.status();
    job.vision_filter = std::move(filter).value();
  }
  return job;
}

void ReportLocalization(MetricsSink* metrics, const std::string& model,
                        const StatusOr<LocalizeResult>& result) {
  {
    // The gauge follows the process's one cache by differences: the
    // exchanged values telescope to the latest size whatever the order.
    static std::atomic<int64_t> reported{0};
    const auto now = static_cast<int64_t>(DistanceFieldCache::Shared().bytes());
    const int64_t before = reported.exchange(now);
    if (now != before)
      metrics->AddToGauge("palletdock_distance_field_cache_bytes", {},
                          static_cast<double>(now - before));
  }
  if (!result.ok()) {
    const bool cancelled = result.status().code() == StatusCode::kCancelled;
    metrics->Increment("palletdock_localizations_total",
                       {{"outcome", cancelled ? "cancelled" : "error"}, {"model", model}});
    return;
  }
  const LocalizeDiagnostics& d = result->diagnostics;
  metrics->Increment("palletdock_localizations_total",
                     {{"outcome", result->accepted ? "accepted" : "rejected"}, {"model", model}});
  metrics->Observe("palletdock_localization_duration_seconds", {}, d.elapsed_seconds);
  metrics->Observe("palletdock_localization_energy_evaluations", {},
                   static_cast<double>(d.energy_evaluations));
  metrics->Observe("palletdock_localization_generations", {}, d.generations);
  if (result->accepted && !result->pallets.empty())
    metrics->Observe("palletdock_localization_match_ratio", {},
                     result->pallets.front().match_ratio);
  if (d.filter_use != FilterUse::kOff)
    metrics->Increment("palletdock_vision_localizations_total",
                       {{"outcome", FilterUseName(d.filter_use)}});
}

LocalizeHandler::LocalizeHandler(const ServerOptions* options, WorkPool* pool, MetricsSink* metrics)
    : options_(options), pool_(pool), metrics_(metrics) {}

void LocalizeHandler::Start(const v1::LocalizeCall& call, v1::LocalizeReply* reply,
                            std::shared_ptr<const std::atomic<bool>> cancelled,
                            std::chrono::system_clock::time_point deadline, UnaryDone done) const {
  StatusOr<LocalizeJob> job = PrepareLocalizeJob(call, *options_);
  if (!job.ok()) {
    done(ToGrpcStatus(job.status()), {});
    return;
  }
  LogFields log = {{"model", CappedText(job->model_name, 128)},
                   {"scans", std::to_string(job->request.scans.size())}};
  auto shared_job = std::make_shared<const LocalizeJob>(std::move(job).value());
  using Outcome = PoolOutcome<StatusOr<LocalizeResult>>;
  RunOnPoolThen<StatusOr<LocalizeResult>>(
      pool_, std::move(cancelled),
      [shared_job](const std::function<bool()>& abandoned) {
        return LocalizeWithVision(Localizer(shared_job->options), shared_job->request,
                                  *shared_job->model, shared_job->vision_filter, {},
                                  [&abandoned](long) { return abandoned(); });
      },
      [metrics = metrics_, shared_job, reply, deadline, log = std::move(log),
       done = std::move(done)](Outcome outcome) mutable {
        if (!outcome.status.ok()) {
          done(outcome.status, std::move(log));
          return;
        }
        // Every search that ran is counted, a stopped one as cancelled.
        if (outcome.result)
          ReportLocalization(metrics, ModelLabel(shared_job->model_name, shared_job->client_model),
                             *outcome.result);
        const grpc::Status status = LocalizeAnswer(outcome.result, outcome.cancelled, deadline,
                                                   outcome.queue_seconds, reply, &log);
        done(status, std::move(log));
      });
}

}  // namespace palletdock::server
