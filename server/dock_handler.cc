#include "server/dock_handler.h"

#include <cctype>
#include <chrono>
#include <cmath>
#include <deque>
#include <memory>
#include <mutex>
#include <utility>

#include "core/geometry/angle.h"
#include "core/model/builtin_models.h"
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

// Finished localizations waiting for the stream thread.
struct Mailbox {
  std::mutex mutex;
  std::deque<std::pair<SessionLocalization, StatusOr<LocalizeResult>>> done;
};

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

}  // namespace

StatusOr<DockStartParams> PrepareDockStart(const v1::DockStart& start,
                                           const ServerOptions& options) {
  DockStartParams params;
  params.truck_id = start.truck_id();
  if (params.truck_id.empty()) return Status::InvalidArgument("start.truck_id: missing");
  if (params.truck_id.size() > kMaxTruckIdLength)
    return Status::InvalidArgument("start.truck_id: longer than " +
                                   std::to_string(kMaxTruckIdLength) + " characters");
  for (char c : params.truck_id) {
    if (!std::isprint(static_cast<unsigned char>(c)) || c == ' ')
      return Status::InvalidArgument("start.truck_id: printable characters without spaces only");
  }
  params.limits = options.planner.limits;
  params.velocity = options.docking.controller.velocity;
  if (Status s = ApplyVehicleParameters(start.vehicle(), "start.vehicle", &params.limits,
                                        &params.velocity);
      !s.ok())
    return s;
  if (std::string error; !params.velocity.IsValid(&error))
    return Status::InvalidArgument("start.vehicle: " + error);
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
  // the window are checked here, before any work, as it checks them.
  if (!params.pallet_prior.IsFinite())
    return Status::InvalidArgument("start.pallet_prior: not finite");
  if (!(std::isfinite(params.search.radius) && params.search.radius > 0.0))
    return Status::InvalidArgument("start.search.radius: must be positive");
  if (!(std::isfinite(params.search.angle) && params.search.angle > 0.0 &&
        params.search.angle <= kPi))
    return Status::InvalidArgument("start.search.angle: must be in (0, pi]");
  if (start.has_model_definition()) {
    if (start.has_model())
      return Status::InvalidArgument("start.model: give either model or model_definition");
    StatusOr<PalletModel> model = ModelFromProto(start.model_definition());
    if (!model.ok()) return Prefixed("start.model_definition.", model.status());
    params.model = std::make_shared<const PalletModel>(std::move(model).value());
    params.model_name = params.model->name();
  } else {
    params.model_name = start.has_model() ? start.model() : "euro";
    StatusOr<PalletModel> model = BuiltinModel(params.model_name);
    if (!model.ok())
      return Status::InvalidArgument("start.model: '" + params.model_name +
                                     "' is not a built-in model");
    params.model = std::make_shared<const PalletModel>(std::move(model).value());
  }
  return params;
}

StatusOr<Posture> PrepareOdometry(const v1::Odometry& odometry) {
  if (!odometry.has_stamp() || !std::isfinite(odometry.stamp()))
    return Status::InvalidArgument("odometry.stamp: missing");
  StatusOr<Posture> posture = PostureFromProto(odometry.posture());
  if (!posture.ok()) return Prefixed("odometry.posture.", posture.status());
  if (!posture->IsFinite()) return Status::InvalidArgument("odometry.posture.x: not finite");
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
      metrics_(metrics) {}

grpc::Status DockHandler::Handle(
    grpc::ServerContext* context,
    grpc::ServerReaderWriter<v1::DockResponse, v1::DockRequest>* stream, LogFields* log) const {
  v1::DockRequest request;
  if (!stream->Read(&request))
    return grpc::Status(grpc::StatusCode::CANCELLED, "stream ended before its start message");
  metrics_->Increment("palletdock_stream_messages_received_total",
                      {{"kind", KindName(request.kind_case())}});
  if (!request.has_start())
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                        "start: the first message of a Dock stream must be start");
  StatusOr<DockStartParams> params = PrepareDockStart(request.start(), *options_);
  if (!params.ok()) return ToGrpcStatus(params.status());
  const std::string truck = params->truck_id;
  log->emplace_back("truck", truck);
  if (grpc::Status identity =
          CheckTruckIdentity(options_->tls.mutual(), IdentityOf(*context), "start.truck_id", truck);
      !identity.ok())
    return identity;
  if (!truck_limits_->requests.Admit(truck)) {
    metrics_->Increment("palletdock_rate_limited_total", {{"rpc", "Dock"}, {"limit", "requests"}});
    return grpc::Status(
        grpc::StatusCode::RESOURCE_EXHAUSTED,
        RateLimitMessage(truck, "rate_limits.requests", truck_limits_->requests.limit()));
  }
  switch (sessions_->Register(truck)) {
    case SessionRegistry::Outcome::kRegistered:
      break;
    case SessionRegistry::Outcome::kDuplicate:
      return grpc::Status(grpc::StatusCode::ALREADY_EXISTS,
                          "start.truck_id: truck '" + truck +
                              "' already has a Dock stream; end it before opening another");
    case SessionRegistry::Outcome::kFull:
      return grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                          "too many Dock streams (limits.max_streams = " +
                              std::to_string(options_->limits.max_streams) + ")");
  }
  metrics_->AddToGauge("palletdock_dock_streams_active", {}, 1.0);
  LogEvent("dock_start", {{"truck", truck}, {"model", params->model_name}});

  const std::string model_name = params->model_name;
  const std::shared_ptr<const PalletModel> model = params->model;
  DockingSession session(options_->docking, std::move(params).value());
  auto mailbox = std::make_shared<Mailbox>();
  const LocalizerOptions localizer_options = options_->localizer;
  std::vector<v1::DockResponse> out;
  bool writable = true;

  auto send = [&] {
    for (v1::DockResponse& response : out) {
      if (writable && !stream->Write(response)) writable = false;
      if (writable)
        metrics_->Increment("palletdock_stream_messages_sent_total",
                            {{"kind", KindName(response.kind_case())}});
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
      std::lock_guard<std::mutex> lock(mailbox->mutex);
      done.swap(mailbox->done);
    }
    for (auto& [job, result] : done) {
      ReportLocalization(metrics_, model_name, result);
      session.OnLocalized(job, result, &out);
    }
  };

  v1::DockStateChange* first = out.emplace_back().mutable_state();
  first->set_state(v1::DOCK_STATE_LOCALIZING);
  send();

  grpc::Status status = grpc::Status::OK;
  while (!session.finished() && writable && stream->Read(&request)) {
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
      const v1::Odometry& odometry = request.odometry();
      StatusOr<Posture> posture = PrepareOdometry(odometry);
      if (!posture.ok()) {
        status = ToGrpcStatus(posture.status());
        break;
      }
      session.OnOdometry(*posture, odometry.stamp(), odometry.sequence(), &out);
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
      const double stamp = request.scan().has_stamp() ? request.scan().stamp() : 0.0;
      std::optional<SessionLocalization> job = session.OnScan(std::move(scan).value(), stamp);
      if (job) {
        auto shared_job = std::make_shared<SessionLocalization>(std::move(*job));
        const bool queued = pool_->TrySubmit([shared_job, mailbox, model, localizer_options] {
          StatusOr<LocalizeResult> result =
              Localizer(localizer_options).Localize(shared_job->request, *model);
          std::lock_guard<std::mutex> lock(mailbox->mutex);
          mailbox->done.emplace_back(std::move(*shared_job), std::move(result));
        });
        if (!queued) session.OnLocalizationRefused();
      }
      send();
    } else if (request.has_cancel()) {
      session.Cancel(request.cancel().reason().empty() ? "by the truck" : request.cancel().reason(),
                     &out);
      send();
    } else if (request.has_start()) {
      status = grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                            "start: sent twice (a stream serves one docking)");
      break;
    } else {
      status = grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "kind: empty request");
      break;
    }
  }
  if (!session.finished()) {
    session.Cancel(status.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED
                       ? "rate limited: " + status.error_message()
                   : !status.ok()           ? "bad input: " + status.error_message()
                   : context->IsCancelled() ? std::string("stream cancelled")
                                            : std::string("stream ended by the truck"),
                   &out);
    send();
  }
  metrics_->Increment("palletdock_dockings_total",
                      {{"state", StateName(session.state())},
                       {"cause", session.final_reason().rfind("cancelled", 0) == 0 ? "cancelled"
                                 : session.state() == v1::DOCK_STATE_DOCKED        ? "docked"
                                                                                   : "failure"}});
  log->emplace_back("state", StateName(session.state()));
  log->emplace_back("reason", session.final_reason());
  metrics_->AddToGauge("palletdock_dock_streams_active", {}, -1.0);
  sessions_->Unregister(truck);
  return status;
}

}  // namespace palletdock::server
