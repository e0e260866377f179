#include "server/dock_handler.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <memory>
#include <mutex>
#include <tuple>
#include <utility>
#include <variant>

#include "core/geometry/angle.h"
#include "core/vision/colour_model.h"
#include "core/vision/colour_point_filter.h"
#include "core/vision/vision_localization.h"
#include "proto/convert/calibration_adapter.h"
#include "proto/convert/call_model.h"
#include "proto/convert/colour_model_adapter.h"
#include "proto/convert/docking_adapter.h"
#include "proto/convert/encoded_image_size.h"
#include "proto/convert/image_decoding.h"
#include "proto/convert/path_adapter.h"
#include "proto/convert/pose_adapter.h"
#include "proto/convert/scan_adapter.h"
#include "proto/convert/vehicle_adapter.h"
#include "server/grpc_status.h"
#include "server/localization_metrics.h"
#include "server/log.h"
#include "server/malformed_request.h"
#include "server/request_checks.h"
#include "server/tls_identity.h"

namespace palletdock::server {
namespace {

constexpr size_t kMaxTruckIdLength = 128;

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

// The `cause` label of palletdock_dockings_total (docs/operations.md): the
// end's code folded into docked, cancelled (from outside), idle, failure.
const char* DockingsCauseLabel(DockEndCause cause) {
  if (cause == DockEndCause::kIdleTimeout) return "idle";
  if (cause == DockEndCause::kDocked) return "docked";
  if (IsCancellation(cause)) return "cancelled";
  return "failure";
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

// Odometry postures and the LIDAR's mounting in bounds a real truck keeps:
// finite but huge values (x = 1e62) are no posture and would go on into the
// controller, the logs and the fleet page.
constexpr double kMaxOdometryCoordinate = 1e6;  // m: 1000 km from the odometry origin
constexpr double kMaxOdometryHeading = 1e4;     // rad: an unwrapped heading of ~1600 turns
constexpr double kMaxCurvature = 1e3;           // 1/m: a 1 mm turning radius
constexpr double kMaxMountingOffset = 10.0;     // m from the truck's reference point

std::string Number(double v) {
  char text[32];
  std::snprintf(text, sizeof(text), "%g", v);
  return text;
}

Status CheckBound(double value, double bound, const std::string& field, const char* unit) {
  if (std::abs(value) <= bound) return Status::Ok();
  return Status::InvalidArgument(field + ": " + Number(value) + " is outside [-" + Number(bound) +
                                 ", " + Number(bound) + "] " + unit);
}

Status CheckOdometryPosture(const Posture& p) {
  for (const auto& [value, bound, field, unit] :
       {std::tuple{p.x, kMaxOdometryCoordinate, "odometry.posture.x", "m"},
        std::tuple{p.y, kMaxOdometryCoordinate, "odometry.posture.y", "m"},
        std::tuple{p.theta, kMaxOdometryHeading, "odometry.posture.theta", "rad"},
        std::tuple{p.kappa, kMaxCurvature, "odometry.posture.kappa", "1/m"}})
    if (Status s = CheckBound(value, bound, field, unit); !s.ok()) return s;
  return Status::Ok();
}

Status CheckMounting(const Pose2d& m) {
  for (const auto& [value, bound, field, unit] :
       {std::tuple{m.x, kMaxMountingOffset, "start.sensor_mounting.x", "m"},
        std::tuple{m.y, kMaxMountingOffset, "start.sensor_mounting.y", "m"},
        std::tuple{m.theta, 2.0 * M_PI, "start.sensor_mounting.theta", "rad"}})
    if (Status s = CheckBound(value, bound, field, unit); !s.ok()) return s;
  return Status::Ok();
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
    if (!stated.ok()) return stated.status().WithPrefix("image.image.data: ");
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
  StatusOr<cv::Mat> bgr = DecodeImage(image.image(), ImageLimitsOf(limits));
  if (!bgr.ok()) return bgr.status().WithPrefix("image.");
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
  PALLETDOCK_RETURN_IF_ERROR(ValidateTruckId(params.truck_id, "start.truck_id"));
  params.session.limits = options.docking.planner.limits;
  params.session.velocity = options.docking.controller.velocity;
  PALLETDOCK_RETURN_IF_ERROR(ApplyVehicleParameters(
      start.vehicle(), "start.vehicle", &params.session.limits, &params.session.velocity));
  if (std::string error; !params.session.velocity.IsValid(&error))
    return Status::InvalidArgument("start.vehicle: " + error);
  if (start.vehicle().has_stopping_lag()) {
    const double lag = start.vehicle().stopping_lag();
    if (!(std::isfinite(lag) && lag >= 0.0 && lag <= 2.0))
      return Status::InvalidArgument("start.vehicle.stopping_lag: must be in [0, 2] seconds");
    params.session.stopping_lag = lag;
  }
  if (start.has_sensor_mounting()) {
    StatusOr<Pose2d> mounting = PoseFromProto(start.sensor_mounting());
    if (!mounting.ok()) return mounting.status().WithPrefix("start.sensor_mounting.");
    if (!mounting->IsFinite()) return Status::InvalidArgument("start.sensor_mounting: not finite");
    if (Status s = CheckMounting(*mounting); !s.ok()) return s;
    params.session.sensor_mounting = *mounting;
  }
  if (!start.has_pallet_prior()) return Status::InvalidArgument("start.pallet_prior: missing");
  StatusOr<Pose2d> prior = PoseFromProto(start.pallet_prior());
  if (!prior.ok()) return prior.status().WithPrefix("start.pallet_prior.");
  params.session.pallet_prior = *prior;
  if (start.search().has_radius()) params.session.search.radius = start.search().radius();
  if (start.search().has_angle()) params.session.search.angle = start.search().angle();
  // ValidateLocalizeRequest needs the scans, which come later: the prior and
  // the window are checked here, before any work, by the same rules (every
  // fix would otherwise fail on them and the stream sit in LOCALIZING).
  // (Checked apart, so that each error gets its own field's prefix.)
  if (Status s = ValidatePriorAndSearch(params.session.pallet_prior, SearchWindow{}); !s.ok())
    return s.WithPrefix("start.pallet_");
  if (Status s = ValidatePriorAndSearch(std::nullopt, params.session.search); !s.ok())
    return s.WithPrefix("start.");
  StatusOr<CallModel> model =
      ModelOfCall(start.has_model() ? std::optional<std::string>(start.model()) : std::nullopt,
                  start.has_model_definition() ? &start.model_definition() : nullptr,
                  ClientModelLimitsOf(options.limits), "start.model", "start.model_definition",
                  &options.site_models);
  if (!model.ok()) return model.status();
  params.model = std::move(model->model);
  params.model_name = std::move(model->name);
  params.client_model = model->client_model;
  if (start.has_calibration()) {
    StatusOr<CameraCalibration> calibration = CalibrationFromProto(start.calibration());
    if (!calibration.ok()) return calibration.status().WithPrefix("start.calibration.");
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
    if (!colour.ok()) return colour.status().WithPrefix("start.colour_model.");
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
  if (!posture.ok()) return posture.status().WithPrefix("odometry.posture.");
  if (!posture->IsFinite()) return Status::InvalidArgument("odometry.posture.x: not finite");
  if (Status s = CheckOdometryPosture(*posture); !s.ok()) return s;
  if (odometry.has_command_delay() &&
      !(std::isfinite(odometry.command_delay()) && odometry.command_delay() >= 0.0 &&
        odometry.command_delay() <= 1.0))
    return Status::InvalidArgument("odometry.command_delay: must be in [0, 1] seconds");
  return posture;
}

StatusOr<LaserScan> PrepareDockScan(const v1::LaserScan& scan, const RequestLimits& limits) {
  PALLETDOCK_RETURN_IF_ERROR(CheckBeamLimits(scan, limits, "scan"));
  StatusOr<LaserScan> translated = ScanFromProto(scan);
  if (!translated.ok()) return translated.status().WithPrefix("scan.");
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
      image_budget_(options->limits.max_image_memory_bytes, metrics) {}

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
    std::vector<DockingEvent> resumed;
    (*slot)->session->Resumed(&resumed);
    for (const DockingEvent& event : resumed) out->push_back(DockingEventToProto(event));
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
  created->session = std::make_unique<DockingSession>(options_->docking, params->session);
  // Without mutual TLS nothing says who a client is: one connection may hold
  // only so many sessions (a truck needs one).
  switch (sessions_->Register(
      created, context, request.start().replaces_token(), options_->tls.mutual(),
      options_->tls.mutual() ? 0 : options_->limits.max_streams_per_connection)) {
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
    case SessionRegistry::Outcome::kConnectionFull:
      metrics_->Increment("palletdock_rate_limited_total",
                          {{"rpc", "Dock"}, {"limit", "streams_per_connection"}});
      return grpc::Status(
          grpc::StatusCode::RESOURCE_EXHAUSTED,
          "too many Dock streams on this connection (limits.max_streams_per_connection = " +
              std::to_string(options_->limits.max_streams_per_connection) +
              " without mutual TLS); a truck needs one, a gateway for many trucks mutual TLS "
              "or a higher limit");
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

// One Dock stream attached to its session, from the first answers to the
// end: the stream's thread reads the truck's messages and hands each to the
// method of its kind; a kind's method returns a status other than OK to end
// the stream with it.
class DockHandler::Stream {
 public:
  Stream(const DockHandler* handler, grpc::ServerContext* context, ParsingDockStream* stream,
         std::shared_ptr<DockSessionSlot> slot, std::vector<v1::DockResponse> first)
      : handler_(*handler),
        context_(context),
        stream_(stream),
        slot_(std::move(slot)),
        session_(*slot_->session),
        truck_(slot_->truck_id),
        out_(std::move(first)) {}

  // Reads and answers until the session ends, the truck stops or the stream
  // breaks; then leaves the session as it should be (see Finish).
  grpc::Status Run(LogFields* log) {
    Send();
    grpc::Status status = grpc::Status::OK;
    v1::DockRequest request;
    while (status.ok() && !session_.finished() && writable_ && stream_->Read(&request)) {
      slot_->Touch();
      received_ = std::chrono::steady_clock::now();
      handler_.metrics_->Increment("palletdock_stream_messages_received_total",
                                   {{"kind", KindName(request.kind_case())}});
      status = Admit();
      if (!status.ok()) break;
      DrainMailbox();
      status = Dispatch(request);
    }
    // A message that did not parse ends the reads like a closed stream;
    // it is bad input, counted and logged as malformed.
    if (status.ok() && stream_->malformed()) {
      log->emplace_back("malformed", "yes");
      status = MalformedRequest("Dock", "palletdock.v1.DockRequest", handler_.metrics_);
    }
    return Finish(status, log);
  }

  // Whether the stream broke and the session is to be parked for a resume.
  bool broken() const { return broken_; }

 private:
  // The truck's stream_messages rate limit.
  grpc::Status Admit() const {
    TruckLimits& limits = *handler_.truck_limits_;
    if (limits.stream_messages.Admit(truck_)) return grpc::Status::OK;
    handler_.metrics_->Increment("palletdock_rate_limited_total",
                                 {{"rpc", "Dock"}, {"limit", "stream_messages"}});
    return grpc::Status(
        grpc::StatusCode::RESOURCE_EXHAUSTED,
        RateLimitMessage(truck_, "rate_limits.stream_messages", limits.stream_messages.limit()));
  }

  grpc::Status Dispatch(const v1::DockRequest& request) {
    switch (request.kind_case()) {
      case v1::DockRequest::kOdometry:
        return OnOdometry(request.odometry());
      case v1::DockRequest::kScan:
        return OnScan(request.scan());
      case v1::DockRequest::kImage:
        return OnImage(request.image());
      case v1::DockRequest::kCancel:
        return OnCancel(request.cancel());
      case v1::DockRequest::kStart:
        return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                            "start: sent twice (a stream serves one docking)");
      case v1::DockRequest::kResume:
        return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                            "resume: only the first message of a stream may be resume");
      case v1::DockRequest::KIND_NOT_SET:
        break;
    }
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "kind: empty request");
  }

  // Every odometry update is answered at once with one command.
  grpc::Status OnOdometry(const v1::Odometry& odometry) {
    StatusOr<Posture> posture = PrepareOdometry(odometry);
    if (!posture.ok()) return ToGrpcStatus(posture.status());
    session_.OnOdometry(*posture, odometry.stamp(), odometry.sequence(),
                        odometry.has_command_delay()
                            ? std::optional<double>(odometry.command_delay())
                            : std::nullopt,
                        &events_);
    Send();
    handler_.metrics_->Observe(
        "palletdock_control_cycle_seconds", {},
        std::chrono::duration<double>(std::chrono::steady_clock::now() - received_).count());
    return grpc::Status::OK;
  }

  // A scan starts a localization on the pool when the session wants one.
  grpc::Status OnScan(const v1::LaserScan& message) {
    StatusOr<LaserScan> scan = PrepareDockScan(message, handler_.options_->limits);
    if (!scan.ok()) return ToGrpcStatus(scan.status());
    const std::optional<double> stamp =
        message.has_stamp() ? std::optional<double>(message.stamp()) : std::nullopt;
    std::optional<SessionLocalization> job = session_.OnScan(std::move(scan).value(), stamp);
    if (job && !Submit(std::move(*job))) session_.OnLocalizationRefused();
    Send();
    return grpc::Status::OK;
  }

  // A camera image is kept (the latest few) for the localizations' vision
  // filter, or dropped when the server's image memory is full.
  grpc::Status OnImage(const v1::DockImage& message) {
    const RequestLimits& limits = handler_.options_->limits;
    // The oldest kept image goes first, so that its bytes count for the new one.
    if (slot_->calibration && slot_->images.size() >= ImagesKept(*slot_->calibration, limits))
      slot_->images.pop_front();
    StatusOr<StampedImage> image =
        PrepareDockImage(message, slot_->calibration, limits, &handler_.image_budget_);
    if (!image.ok()) return ToGrpcStatus(image.status());
    if (image->bgr) {
      slot_->images.push_back(std::move(image).value());
      return grpc::Status::OK;
    }
    handler_.metrics_->Increment("palletdock_images_dropped_total", {{"reason", "memory"}});
    if (!dropped_logged_) {  // one log line per stream, the counter counts each
      LogEvent("dock_image_dropped",
               {{"truck", truck_},
                {"reason", "limits.max_image_memory_bytes reached"},
                {"used_bytes", std::to_string(handler_.image_budget_.used())}});
      dropped_logged_ = true;
    }
    return grpc::Status::OK;
  }

  grpc::Status OnCancel(const v1::DockCancel& cancel) {
    // Kept for the fleet page and logged: cut as error texts are.
    session_.Cancel(DockEndCause::kCancelledByTruck,
                    cancel.reason().empty() ? "by the truck"
                                            : CappedText(cancel.reason(), kMaxErrorMessageBytes),
                    &events_);
    Send();
    return grpc::Status::OK;
  }

  // Writes the session's events and the answers waiting, in order.
  void Send() {
    for (const DockingEvent& event : events_) {
      out_.push_back(DockingEventToProto(event));
      if (const auto* change = std::get_if<DockingStateChange>(&event))
        LogEvent("dock_state", {{"truck", truck_},
                                {"state", DockingStateName(change->state)},
                                {"cause", DockEndCauseName(change->cause)},
                                {"reason", change->reason}});
    }
    if (slot_->trace) slot_->trace->Record(events_);
    events_.clear();
    for (v1::DockResponse& response : out_) {
      if (writable_ && !stream_->Write(response)) writable_ = false;
      if (writable_) {
        slot_->Touch();
        handler_.metrics_->Increment("palletdock_stream_messages_sent_total",
                                     {{"kind", KindName(response.kind_case())}});
      }
    }
    out_.clear();
  }

  // Hands the session the localizations the pool finished.
  void DrainMailbox() {
    std::deque<std::pair<SessionLocalization, StatusOr<LocalizeResult>>> done;
    {
      std::lock_guard<std::mutex> lock(slot_->mailbox->mutex);
      done.swap(slot_->mailbox->done);
    }
    for (auto& [job, result] : done) {
      ReportLocalization(handler_.metrics_, ModelLabel(slot_->model_name, slot_->client_model),
                         result);
      if (slot_->trace) slot_->trace->Localized(job.initial, job.request, result);
      session_.OnLocalized(job, result, &events_);
    }
  }

  // Runs a localization of the session on the pool, with the vision filter
  // of the image nearest in time to its scans when the truck sends images.
  bool Submit(SessionLocalization job) {
    std::shared_ptr<const cv::Mat> image;
    if (const StampedImage* nearest = NearestImage(slot_->images, job.scan_stamp))
      image = nearest->bgr;
    auto shared_job = std::make_shared<SessionLocalization>(std::move(job));
    return handler_.pool_->TrySubmit(
        [shared_job, image, calibration = slot_->calibration, colour = slot_->colour_model,
         mailbox = slot_->mailbox, ended = slot_->ended, model = slot_->model,
         localizer_options = handler_.options_->localizer] {
          StatusOr<LocalizeResult> result = Status::Internal("not run");
          Status filter_status;
          std::shared_ptr<const ColourPointFilter> vision;
          if (image) {
            StatusOr<std::shared_ptr<ColourPointFilter>> filter = ColourPointFilter::Create(
                *calibration, *image, *colour, ColourFilterOptions(), *model,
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
        },
        WorkClass{"truck:" + truck_});
  }

  // A stream that broke (the network, or the call cancelled) leaves the
  // session parked for a resume, even a finished one whose end the truck
  // may not have heard. Bad input, an idle stream and the truck closing its
  // side end the docking.
  grpc::Status Finish(grpc::Status status, LogFields* log) {
    const bool idle = slot_->idle_expired.load();
    broken_ = !idle && status.ok() && (context_->IsCancelled() || !writable_);
    const bool broken = broken_;
    if (!session_.finished() && !broken) {
      if (idle) {
        status =
            grpc::Status(grpc::StatusCode::DEADLINE_EXCEEDED,
                         "idle timeout: nothing read from or written to the truck for " +
                             std::to_string(handler_.sessions_->idle_timeout_seconds()) + " s");
      }
      const DockEndCause cause = idle ? DockEndCause::kIdleTimeout
                                 : status.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED
                                     ? DockEndCause::kRateLimited
                                 : !status.ok() ? DockEndCause::kBadInput
                                                : DockEndCause::kStreamEnded;
      session_.Cancel(cause,
                      cause == DockEndCause::kIdleTimeout ? status.error_message()
                      : cause == DockEndCause::kRateLimited
                          ? "rate limited: " + status.error_message()
                      : cause == DockEndCause::kBadInput ? "bad input: " + status.error_message()
                                                         : std::string("stream ended by the truck"),
                      &events_);
      Send();
    }
    const std::string state = DockingStateName(session_.state());
    if (!broken) {
      handler_.metrics_->Increment(
          "palletdock_dockings_total",
          {{"state", state}, {"cause", idle ? "idle" : DockingsCauseLabel(session_.end_cause())}});
    }
    // A parked session keeps no decoded images: they are stale by the resume.
    if (broken) slot_->images.clear();
    log->emplace_back("state", broken ? "parked" : state);
    log->emplace_back("reason", broken ? "stream broke" : session_.final_reason());
    return status;
  }

  const DockHandler& handler_;
  grpc::ServerContext* context_;
  ParsingDockStream* stream_;
  std::shared_ptr<DockSessionSlot> slot_;
  DockingSession& session_;
  const std::string truck_;
  std::vector<v1::DockResponse> out_;               // answers to write, in order
  std::vector<DockingEvent> events_;                // the session's, written after out_
  std::chrono::steady_clock::time_point received_;  // of the message being handled
  bool writable_ = true;
  bool dropped_logged_ = false;
  bool broken_ = false;
};

grpc::Status DockHandler::Handle(grpc::ServerContext* context, ParsingDockStream* stream,
                                 LogFields* log) const {
  v1::DockRequest request;
  sessions_->Opening(context);
  const bool opened = stream->Read(&request);
  sessions_->Opened(context);
  if (stream->malformed()) {
    log->emplace_back("malformed", "yes");
    return MalformedRequest("Dock", "palletdock.v1.DockRequest", metrics_);
  }
  if (!opened)
    return grpc::Status(grpc::StatusCode::CANCELLED,
                        context->IsCancelled()
                            ? "stream ended before its start message (or idle timeout before it)"
                            : "stream ended before its start message");
  metrics_->Increment("palletdock_stream_messages_received_total",
                      {{"kind", KindName(request.kind_case())}});
  std::shared_ptr<DockSessionSlot> slot;
  std::vector<v1::DockResponse> first;
  if (grpc::Status attached = Attach(context, request, &slot, &first, log); !attached.ok())
    return attached;
  metrics_->AddToGauge("palletdock_dock_streams_active", {}, 1.0);
  Stream attached(this, context, stream, slot, std::move(first));
  const grpc::Status status = attached.Run(log);
  metrics_->AddToGauge("palletdock_dock_streams_active", {}, -1.0);
  sessions_->Detach(*slot, attached.broken());
  return status;
}

}  // namespace palletdock::server
