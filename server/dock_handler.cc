#include "server/dock_handler.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <deque>
#include <memory>
#include <mutex>
#include <utility>

#include "core/geometry/angle.h"
#include "core/model/builtin_models.h"
#include "core/vision/colour_model.h"
#include "core/vision/colour_point_filter.h"
#include "core/vision/vision_localization.h"
#include "server/adapters/calibration_adapter.h"
#include "server/adapters/encoded_image_size.h"
#include "server/adapters/colour_model_adapter.h"
#include "server/adapters/model_adapter.h"
#include "server/adapters/path_adapter.h"
#include "server/adapters/pose_adapter.h"
#include "server/adapters/scan_adapter.h"
#include "server/grpc_status.h"
#include "server/localize_handler.h"
#include "server/plan_path_handler.h"
#include "server/tls_identity.h"

namespace palletdock::server {
namespace {

constexpr size_t kMaxTruckIdLength = 128;

Status Prefixed(const std::string& prefix, const Status& status) {
  return Status(status.code(), prefix + status.message());
}

const char* KindName(v1::DockRequest::KindCase kind) {
  switch (kind) {
    case v1::DockRequest::kStart:
      return "start";
    case v1::DockRequest::kScan:
      return "scan";
    case v1::DockRequest::kOdometry:
      return "odometry";
    case v1::DockRequest::kCancel:
      return "cancel";
    case v1::DockRequest::kImage:
      return "image";
    case v1::DockRequest::kResume:
      return "resume";
    case v1::DockRequest::KIND_NOT_SET:
      break;
  }
  return "empty";
}

const char* KindName(v1::DockResponse::KindCase kind) {
  switch (kind) {
    case v1::DockResponse::kState:
      return "state";
    case v1::DockResponse::kLocalization:
      return "localization";
    case v1::DockResponse::kPath:
      return "path";
    case v1::DockResponse::kCommand:
      return "command";
    case v1::DockResponse::kSession:
      return "session";
    case v1::DockResponse::KIND_NOT_SET:
      break;
  }
  return "empty";
}

std::string StateName(v1::DockState state) {
  std::string name = v1::DockState_Name(state);
  const std::string prefix = "DOCK_STATE_";
  if (name.rfind(prefix, 0) == 0) name = name.substr(prefix.size());
  for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return name;
}

// Images kept per session for matching to scans: a few camera frames
// cover the time between two localizations' scans at any camera rate.
constexpr size_t kImagesKept = 4;

// Bytes of one decoded (8-bit BGR) image of the calibration's size.
int64_t DecodedImageBytes(const CameraCalibration& calibration) {
  return static_cast<int64_t>(calibration.image_width) * calibration.image_height * 3;
}

// The kept image nearest in time to `stamp`, if any.
const StampedImage* NearestImage(const std::deque<StampedImage>& images, double stamp) {
  const StampedImage* best = nullptr;
  for (const StampedImage& image : images) {
    if (best == nullptr || std::abs(image.stamp - stamp) < std::abs(best->stamp - stamp))
      best = &image;
  }
  return best;
}

Status ValidateTruckId(const std::string& truck_id, const std::string& field) {
  if (truck_id.empty()) return Status::InvalidArgument(field + ": missing");
  if (truck_id.size() > kMaxTruckIdLength)
    return Status::InvalidArgument(field + ": longer than " + std::to_string(kMaxTruckIdLength) +
                                   " characters");
  for (char c : truck_id) {
    if (!std::isprint(static_cast<unsigned char>(c)) || c == ' ')
      return Status::InvalidArgument(field + ": printable characters without spaces only");
  }
  return Status::Ok();
}

}  // namespace

size_t ImagesKept(const CameraCalibration& calibration, const RequestLimits& limits) {
  const int64_t image_bytes = DecodedImageBytes(calibration);
  const int64_t fit = image_bytes > 0 ? limits.max_session_image_bytes / image_bytes : 1;
  return static_cast<size_t>(std::clamp<int64_t>(fit, 1, kImagesKept));
}

StatusOr<StampedImage> PrepareDockImage(const v1::DockImage& image,
                                        const std::optional<CameraCalibration>& calibration,
                                        const RequestLimits& limits, ImageMemoryBudget* budget) {
  if (!calibration)
    return Status::InvalidArgument(
        "image: the stream's start message gave no calibration (start.calibration)");
  if (!image.has_stamp() || !std::isfinite(image.stamp()))
    return Status::InvalidArgument("image.stamp: missing");
  const std::string& data = image.image().data();
  if (data.size() > static_cast<size_t>(limits.max_stream_image_bytes))
    return Status::InvalidArgument(
        "image.image.data: " + std::to_string(data.size()) + " bytes, more than the limit of " +
        std::to_string(limits.max_stream_image_bytes) + " (limits.max_stream_image_bytes)");
  auto wrong_size = [&](int64_t width, int64_t height) {
    return Status::InvalidArgument(
        "image.image: " + std::to_string(width) + " x " + std::to_string(height) +
        " pixels, but start.calibration is for " + std::to_string(calibration->image_width) +
        " x " + std::to_string(calibration->image_height));
  };
  // The size the message states, before anything is decoded.
  if (image.image().encoding().empty() && !data.empty()) {
    StatusOr<ImageSize> stated = EncodedImageSize(data);
    if (!stated.ok()) return Prefixed("image.image.data: ", stated.status());
    if (stated->width != calibration->image_width || stated->height != calibration->image_height)
      return wrong_size(stated->width, stated->height);
  } else if (!image.image().encoding().empty() &&
             (image.image().width() != calibration->image_width ||
              image.image().height() != calibration->image_height)) {
    return wrong_size(image.image().width(), image.image().height());
  }
  std::shared_ptr<ImageMemoryBudget::Reservation> reservation;
  if (budget != nullptr) {
    reservation = budget->TryReserve(DecodedImageBytes(*calibration));
    if (!reservation) return StampedImage{image.stamp(), nullptr};
  }
  StatusOr<cv::Mat> bgr = DecodeImage(image.image(), limits);
  if (!bgr.ok()) return Prefixed("image.", bgr.status());
  if (bgr->cols != calibration->image_width || bgr->rows != calibration->image_height)
    return wrong_size(bgr->cols, bgr->rows);
  StampedImage stamped;
  stamped.stamp = image.stamp();
  // The reservation lasts as long as the pixels, wherever they are held.
  stamped.bgr = std::shared_ptr<const cv::Mat>(new cv::Mat(std::move(bgr).value()),
                                               [reservation](const cv::Mat* mat) mutable {
                                                 delete mat;
                                                 reservation.reset();
                                               });
  return stamped;
}

StatusOr<DockStartParams> PrepareDockStart(const v1::DockStart& start,
                                           const ServerOptions& options) {
  DockStartParams params;
  params.truck_id = start.truck_id();
  if (Status s = ValidateTruckId(params.truck_id, "start.truck_id"); !s.ok()) return s;
  params.limits = options.planner.limits;
  params.velocity = options.docking.controller.velocity;
  if (Status s = ApplyVehicleParameters(start.vehicle(), "start.vehicle", &params.limits,
                                        &params.velocity);
      !s.ok())
    return s;
  if (std::string error; !params.velocity.IsValid(&error))
    return Status::InvalidArgument("start.vehicle: " + error);
  if (start.vehicle().has_stopping_lag()) {
    const double lag = start.vehicle().stopping_lag();
    if (!(std::isfinite(lag) && lag >= 0.0 && lag <= 2.0))
      return Status::InvalidArgument("start.vehicle.stopping_lag: must be in [0, 2] seconds");
    params.stopping_lag = lag;
  }
  if (start.has_sensor_mounting()) {
    StatusOr<Pose2d> mounting = PoseFromProto(start.sensor_mounting());
    if (!mounting.ok()) return Prefixed("start.sensor_mounting.", mounting.status());
    if (!mounting->IsFinite()) return Status::InvalidArgument("start.sensor_mounting: not finite");
    params.sensor_mounting = *mounting;
  }
  if (!start.has_pallet_prior()) return Status::InvalidArgument("start.pallet_prior: missing");
  StatusOr<Pose2d> prior = PoseFromProto(start.pallet_prior());
  if (!prior.ok()) return Prefixed("start.pallet_prior.", prior.status());
  params.pallet_prior = *prior;
  if (start.search().has_radius()) params.search.radius = start.search().radius();
  if (start.search().has_angle()) params.search.angle = start.search().angle();
  // ValidateLocalizeRequest needs the scans, which come later: the prior and
  // the window are checked here, before any work, by the same rules (every
  // fix would otherwise fail on them and the stream sit in LOCALIZING).
  if (Status s = ValidatePriorAndSearch(params.pallet_prior, params.search); !s.ok()) {
    const std::string message = s.message();
    return Status::InvalidArgument(
        "start." + (message.rfind("prior", 0) == 0 ? "pallet_" + message : message));
  }
  if (start.has_model_definition()) {
    if (start.has_model())
      return Status::InvalidArgument("start.model: give either model or model_definition");
    StatusOr<std::shared_ptr<const PalletModel>> model =
        ClientModel(start.model_definition(), options.limits, "start.model_definition");
    if (!model.ok()) return model.status();
    params.model = std::move(model).value();
    params.model_name = params.model->name();
    params.client_model = true;
  } else {
    params.model_name = start.has_model() ? start.model() : "euro";
    StatusOr<PalletModel> model = BuiltinModel(params.model_name);
    if (!model.ok())
      return Status::InvalidArgument("start.model: '" + CappedText(params.model_name, 64) +
                                     "' is not a built-in model");
    params.model = std::make_shared<const PalletModel>(std::move(model).value());
  }
  if (start.has_calibration()) {
    StatusOr<CameraCalibration> calibration = CalibrationFromProto(start.calibration());
    if (!calibration.ok()) return Prefixed("start.calibration.", calibration.status());
    // The images of the stream will be this size: refused now if one
    // decoded image could not be kept.
    const int64_t pixels =
        static_cast<int64_t>(calibration->image_width) * calibration->image_height;
    if (pixels > options.limits.max_image_pixels)
      return Status::InvalidArgument("start.calibration.image_width: " + std::to_string(pixels) +
                                     " pixels per image, more than limits.max_image_pixels = " +
                                     std::to_string(options.limits.max_image_pixels));
    if (DecodedImageBytes(*calibration) > options.limits.max_session_image_bytes)
      return Status::InvalidArgument("start.calibration.image_width: a decoded image takes " +
                                     std::to_string(DecodedImageBytes(*calibration)) +
                                     " bytes, more than limits.max_session_image_bytes = " +
                                     std::to_string(options.limits.max_session_image_bytes));
    params.calibration = std::move(calibration).value();
  }
  if (start.has_colour_model()) {
    if (!start.has_calibration())
      return Status::InvalidArgument("start.colour_model: given without start.calibration");
    StatusOr<ColourModel> colour = ColourModelFromProto(start.colour_model());
    if (!colour.ok()) return Prefixed("start.colour_model.", colour.status());
    params.colour_model = std::make_shared<const ColourModel>(std::move(colour).value());
  } else {
    params.colour_model = std::make_shared<const ColourModel>(options.colour_model);
  }
  return params;
}

StatusOr<Posture> PrepareOdometry(const v1::Odometry& odometry) {
  if (!odometry.has_stamp() || !std::isfinite(odometry.stamp()))
    return Status::InvalidArgument("odometry.stamp: missing");
  StatusOr<Posture> posture = PostureFromProto(odometry.posture());
  if (!posture.ok()) return Prefixed("odometry.posture.", posture.status());
  if (!posture->IsFinite()) return Status::InvalidArgument("odometry.posture.x: not finite");
  if (odometry.has_command_delay() &&
      !(std::isfinite(odometry.command_delay()) && odometry.command_delay() >= 0.0 &&
        odometry.command_delay() <= 1.0))
    return Status::InvalidArgument("odometry.command_delay: must be in [0, 1] seconds");
  return posture;
}

StatusOr<LaserScan> PrepareDockScan(const v1::LaserScan& scan, const RequestLimits& limits) {
  if (Status s = CheckBeamLimits(scan, limits, "scan"); !s.ok()) return s;
  StatusOr<LaserScan> translated = ScanFromProto(scan);
  if (!translated.ok()) return Prefixed("scan.", translated.status());
  if (Status s = ValidateScan(*translated); !s.ok()) return s.WithContext("scan");
  return translated;
}

DockHandler::DockHandler(const ServerOptions* options, WorkPool* pool, SessionRegistry* sessions,
                         TruckLimits* truck_limits, MetricsSink* metrics)
    : options_(options),
      pool_(pool),
      sessions_(sessions),
      truck_limits_(truck_limits),
      metrics_(metrics),
      image_budget_(options->limits.max_image_memory_bytes) {}

grpc::Status DockHandler::Admit(grpc::ServerContext* context, const std::string& field,
                                const std::string& truck) const {
  if (grpc::Status identity =
          CheckTruckIdentity(options_->tls.mutual(), IdentityOf(*context), field, truck);
      !identity.ok())
    return identity;
  if (!truck_limits_->requests.Admit(truck)) {
    metrics_->Increment("palletdock_rate_limited_total", {{"rpc", "Dock"}, {"limit", "requests"}});
    return grpc::Status(
        grpc::StatusCode::RESOURCE_EXHAUSTED,
        RateLimitMessage(truck, "rate_limits.requests", truck_limits_->requests.limit()));
  }
  return grpc::Status::OK;
}

grpc::Status DockHandler::Attach(grpc::ServerContext* context, const v1::DockRequest& request,
                                 std::shared_ptr<DockSessionSlot>* slot,
                                 std::vector<v1::DockResponse>* out, LogFields* log) const {
  if (request.has_resume()) {
    const v1::DockResume& resume = request.resume();
    if (Status s = ValidateTruckId(resume.truck_id(), "resume.truck_id"); !s.ok())
      return ToGrpcStatus(s);
    if (resume.token().empty())
      return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "resume.token: missing");
    const std::string& truck = resume.truck_id();
    log->emplace_back("truck", truck);
    if (grpc::Status admitted = Admit(context, "resume.truck_id", truck); !admitted.ok())
      return admitted;
    switch (sessions_->Resume(truck, resume.token(), context, slot)) {
      case SessionRegistry::ResumeOutcome::kResumed:
        break;
      case SessionRegistry::ResumeOutcome::kUnknown:
        return grpc::Status(
            grpc::StatusCode::NOT_FOUND,
            "resume.token: truck '" + truck +
                "' has no session with this token here (the server restarted, or the session "
                "ended or was not resumed within its " +
                std::to_string(sessions_->resume_grace_seconds()) +
                " s grace); start a new docking");
      case SessionRegistry::ResumeOutcome::kBusy:
        return grpc::Status(grpc::StatusCode::UNAVAILABLE,
                            "resume: the session's previous stream has not let go yet; retry");
    }
    log->emplace_back("resumed", "yes");
    LogEvent("dock_resume", {{"truck", truck}});
    v1::DockSession* info = out->emplace_back().mutable_session();
    info->set_token((*slot)->token);
    info->set_resume_grace_seconds(sessions_->resume_grace_seconds());
    info->set_resumed(true);
    (*slot)->session->Resumed(out);
    if ((*slot)->trace) (*slot)->trace->Resumed();
    return grpc::Status::OK;
  }
  if (!request.has_start())
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                        "start: the first message of a Dock stream must be start (or resume)");
  StatusOr<DockStartParams> params = PrepareDockStart(request.start(), *options_);
  if (!params.ok()) return ToGrpcStatus(params.status());
  const std::string truck = params->truck_id;
  log->emplace_back("truck", truck);
  if (grpc::Status admitted = Admit(context, "start.truck_id", truck); !admitted.ok())
    return admitted;
  auto created = std::make_shared<DockSessionSlot>();
  created->truck_id = truck;
  created->token = NewSessionToken();
  created->model_name = params->model_name;
  created->client_model = params->client_model;
  created->model = params->model;
  created->calibration = params->calibration;
  created->colour_model = params->colour_model;
  if (options_->fleet_page)
    created->trace = std::make_shared<SessionTrace>(
        truck, created->model_name, created->calibration.has_value(), created->model);
  created->session = std::make_unique<DockingSession>(options_->docking, std::move(params).value());
  switch (sessions_->Register(created, context, request.start().replaces_token(),
                              options_->tls.mutual())) {
    case SessionRegistry::Outcome::kRegistered:
      break;
    case SessionRegistry::Outcome::kParked:
      return grpc::Status(grpc::StatusCode::ALREADY_EXISTS,
                          "start.truck_id: truck '" + truck +
                              "' has a parked session (its stream broke); resume it, or give "
                              "its token as start.replaces_token to start over, or wait up to " +
                              std::to_string(sessions_->resume_grace_seconds()) +
                              " s for it to expire");
    case SessionRegistry::Outcome::kDuplicate:
      return grpc::Status(grpc::StatusCode::ALREADY_EXISTS,
                          "start.truck_id: truck '" + truck +
                              "' already has a Dock stream; end it before opening another");
    case SessionRegistry::Outcome::kFull:
      return grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                          "too many Dock streams (limits.max_streams = " +
                              std::to_string(options_->limits.max_streams) + ")");
  }
  LogEvent("dock_start", {{"truck", truck},
                          {"model", created->model_name},
                          {"vision", created->calibration ? "yes" : "no"}});
  *slot = std::move(created);
  v1::DockSession* info = out->emplace_back().mutable_session();
  info->set_token((*slot)->token);
  info->set_resume_grace_seconds(sessions_->resume_grace_seconds());
  out->emplace_back().mutable_state()->set_state(v1::DOCK_STATE_LOCALIZING);
  return grpc::Status::OK;
}

grpc::Status DockHandler::Handle(
    grpc::ServerContext* context,
    grpc::ServerReaderWriter<v1::DockResponse, v1::DockRequest>* stream, LogFields* log) const {
  v1::DockRequest request;
  sessions_->Opening(context);
  const bool opened = stream->Read(&request);
  sessions_->Opened(context);
  if (!opened)
    return grpc::Status(grpc::StatusCode::CANCELLED,
                        context->IsCancelled()
                            ? "stream ended before its start message (or idle timeout before it)"
                            : "stream ended before its start message");
  metrics_->Increment("palletdock_stream_messages_received_total",
                      {{"kind", KindName(request.kind_case())}});
  std::shared_ptr<DockSessionSlot> slot;
  std::vector<v1::DockResponse> out;
  if (grpc::Status attached = Attach(context, request, &slot, &out, log); !attached.ok())
    return attached;
  metrics_->AddToGauge("palletdock_dock_streams_active", {}, 1.0);

  const std::string truck = slot->truck_id;
  DockingSession& session = *slot->session;
  const LocalizerOptions localizer_options = options_->localizer;
  bool writable = true;
  bool dropped_logged = false;  // one log line per stream, the counter counts each

  auto send = [&] {
    if (slot->trace) slot->trace->Record(out);
    for (v1::DockResponse& response : out) {
      if (writable && !stream->Write(response)) writable = false;
      if (writable) {
        slot->Touch();
        metrics_->Increment("palletdock_stream_messages_sent_total",
                            {{"kind", KindName(response.kind_case())}});
      }
      if (response.has_state())
        LogEvent("dock_state", {{"truck", truck},
                                {"state", StateName(response.state().state())},
                                {"reason", response.state().reason()}});
    }
    out.clear();
  };
  auto drain_mailbox = [&] {
    std::deque<std::pair<SessionLocalization, StatusOr<LocalizeResult>>> done;
    {
      std::lock_guard<std::mutex> lock(slot->mailbox->mutex);
      done.swap(slot->mailbox->done);
    }
    for (auto& [job, result] : done) {
      ReportLocalization(metrics_, ModelLabel(slot->model_name, slot->client_model), result);
      if (slot->trace) slot->trace->Localized(job.initial, job.request, result);
      session.OnLocalized(job, result, &out);
    }
  };
  // Runs a localization of the session on the pool, with the vision filter
  // of the image nearest in time to its scans when the truck sends images.
  auto submit = [&](SessionLocalization job) {
    std::shared_ptr<const cv::Mat> image;
    if (const StampedImage* nearest = NearestImage(slot->images, job.scan_stamp))
      image = nearest->bgr;
    auto shared_job = std::make_shared<SessionLocalization>(std::move(job));
    return pool_->TrySubmit([shared_job, image, calibration = slot->calibration,
                             colour = slot->colour_model, mailbox = slot->mailbox,
                             ended = slot->ended, model = slot->model, localizer_options] {
      StatusOr<LocalizeResult> result = Status::Internal("not run");
      Status filter_status;
      std::shared_ptr<const ColourPointFilter> vision;
      if (image) {
        StatusOr<std::shared_ptr<ColourPointFilter>> filter =
            ColourPointFilter::Create(*calibration, *image, *colour, ColourFilterOptions(), *model,
                                      shared_job->request.prior, shared_job->request.search);
        if (filter.ok())
          vision = std::move(filter).value();
        else
          filter_status = filter.status().WithContext("vision");
      }
      if (filter_status.ok())
        result = LocalizeWithVision(Localizer(localizer_options), shared_job->request, *model,
                                    vision, {}, [&ended](long) {
                                      // The worker's own calls' events.
                                      WorkPool::HandleEventsWhileBusy();
                                      return ended->load();
                                    });
      else
        result = filter_status;
      std::lock_guard<std::mutex> lock(mailbox->mutex);
      mailbox->done.emplace_back(std::move(*shared_job), std::move(result));
    });
  };

  send();
  grpc::Status status = grpc::Status::OK;
  while (!session.finished() && writable && stream->Read(&request)) {
    slot->Touch();
    const auto received = std::chrono::steady_clock::now();
    metrics_->Increment("palletdock_stream_messages_received_total",
                        {{"kind", KindName(request.kind_case())}});
    if (!truck_limits_->stream_messages.Admit(truck)) {
      metrics_->Increment("palletdock_rate_limited_total",
                          {{"rpc", "Dock"}, {"limit", "stream_messages"}});
      status = grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                            RateLimitMessage(truck, "rate_limits.stream_messages",
                                             truck_limits_->stream_messages.limit()));
      break;
    }
    drain_mailbox();
    if (request.has_odometry()) {
      StatusOr<Posture> posture = PrepareOdometry(request.odometry());
      if (!posture.ok()) {
        status = ToGrpcStatus(posture.status());
        break;
      }
      session.OnOdometry(*posture, request.odometry().stamp(), request.odometry().sequence(),
                         request.odometry().has_command_delay()
                             ? std::optional<double>(request.odometry().command_delay())
                             : std::nullopt,
                         &out);
      send();
      metrics_->Observe(
          "palletdock_control_cycle_seconds", {},
          std::chrono::duration<double>(std::chrono::steady_clock::now() - received).count());
    } else if (request.has_scan()) {
      StatusOr<LaserScan> scan = PrepareDockScan(request.scan(), options_->limits);
      if (!scan.ok()) {
        status = ToGrpcStatus(scan.status());
        break;
      }
      const std::optional<double> stamp =
          request.scan().has_stamp() ? std::optional<double>(request.scan().stamp()) : std::nullopt;
      std::optional<SessionLocalization> job = session.OnScan(std::move(scan).value(), stamp);
      if (job && !submit(std::move(*job))) session.OnLocalizationRefused();
      send();
    } else if (request.has_image()) {
      // The oldest kept image goes first, so that its bytes count for the new one.
      if (slot->calibration &&
          slot->images.size() >= ImagesKept(*slot->calibration, options_->limits))
        slot->images.pop_front();
      StatusOr<StampedImage> image =
          PrepareDockImage(request.image(), slot->calibration, options_->limits, &image_budget_);
      if (!image.ok()) {
        status = ToGrpcStatus(image.status());
        break;
      }
      if (image->bgr) {
        slot->images.push_back(std::move(image).value());
      } else {
        metrics_->Increment("palletdock_images_dropped_total", {{"reason", "memory"}});
        if (!dropped_logged) {
          LogEvent("dock_image_dropped", {{"truck", truck},
                                          {"reason", "limits.max_image_memory_bytes reached"},
                                          {"used_bytes", std::to_string(image_budget_.used())}});
          dropped_logged = true;
        }
      }
    } else if (request.has_cancel()) {
      session.Cancel(request.cancel().reason().empty() ? "by the truck" : request.cancel().reason(),
                     &out);
      send();
    } else if (request.has_start() || request.has_resume()) {
      status = grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                            request.has_start()
                                ? "start: sent twice (a stream serves one docking)"
                                : "resume: only the first message of a stream may be resume");
      break;
    } else {
      status = grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "kind: empty request");
      break;
    }
  }
  // A stream that broke (the network, or the call cancelled) leaves the
  // session parked for a resume, even a finished one whose end the truck
  // may not have heard. Bad input, an idle stream and the truck closing its
  // side end the docking.
  const bool idle = slot->idle_expired.load();
  const bool broken = !idle && status.ok() && (context->IsCancelled() || !writable);
  if (!session.finished() && !broken) {
    if (idle) {
      status = grpc::Status(grpc::StatusCode::DEADLINE_EXCEEDED,
                            "idle timeout: nothing read from or written to the truck for " +
                                std::to_string(sessions_->idle_timeout_seconds()) + " s");
    }
    session.Cancel(idle ? status.error_message()
                   : status.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED
                       ? "rate limited: " + status.error_message()
                   : !status.ok() ? "bad input: " + status.error_message()
                                  : std::string("stream ended by the truck"),
                   &out);
    send();
  }
  if (!broken) {
    metrics_->Increment("palletdock_dockings_total",
                        {{"state", StateName(session.state())},
                         {"cause", idle                                                ? "idle"
                                   : session.final_reason().rfind("cancelled", 0) == 0 ? "cancelled"
                                   : session.state() == v1::DOCK_STATE_DOCKED          ? "docked"
                                                                              : "failure"}});
  }
  // A parked session keeps no decoded images: they are stale by the resume.
  if (broken) slot->images.clear();
  log->emplace_back("state", broken ? "parked" : StateName(session.state()));
  log->emplace_back("reason", broken ? "stream broke" : session.final_reason());
  metrics_->AddToGauge("palletdock_dock_streams_active", {}, -1.0);
  sessions_->Detach(*slot, broken);
  return status;
}

}  // namespace palletdock::server
