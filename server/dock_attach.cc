#include "server/dock_attach.h"

#include <string>
#include <utility>

#include "proto/convert/docking_adapter.h"
#include "server/dock_start_checks.h"
#include "server/grpc_status.h"
#include "server/tls_identity.h"

namespace palletdock::server {
namespace {

// The truck may open a stream (certificate identity, rate limit).
grpc::Status AdmitTruck(const ServiceParts& parts, grpc::ServerContext* context,
                        const std::string& field, const std::string& truck) {
  if (grpc::Status identity =
          CheckTruckIdentity(parts.options->tls.mutual(), IdentityOf(*context), field, truck);
      !identity.ok())
    return identity;
  if (!parts.truck_limits->requests.Admit(truck)) {
    parts.metrics->Increment("palletdock_rate_limited_total",
                             {{"rpc", "Dock"}, {"limit", "requests"}});
    return grpc::Status(
        grpc::StatusCode::RESOURCE_EXHAUSTED,
        RateLimitMessage(truck, "rate_limits.requests", parts.truck_limits->requests.limit()));
  }
  return grpc::Status::OK;
}

// resume: the parked session of the truck whose token it gives, taken over.
grpc::Status Resume(const ServiceParts& parts, grpc::ServerContext* context,
                    const v1::DockRequest& request, std::shared_ptr<DockSessionSlot>* slot,
                    std::vector<v1::DockResponse>* out, LogFields* log) {
  const v1::DockResume& resume = request.resume();
  if (Status s = ValidateTruckId(resume.truck_id(), "resume.truck_id"); !s.ok())
    return ToGrpcStatus(s);
  if (resume.token().empty())
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "resume.token: missing");
  const std::string& truck = resume.truck_id();
  log->emplace_back("truck", truck);
  if (grpc::Status admitted = AdmitTruck(parts, context, "resume.truck_id", truck); !admitted.ok())
    return admitted;
  switch (parts.sessions->Resume(truck, resume.token(), context, slot)) {
    case SessionRegistry::ResumeOutcome::kResumed:
      break;
    case SessionRegistry::ResumeOutcome::kUnknown:
      return grpc::Status(
          grpc::StatusCode::NOT_FOUND,
          "resume.token: truck '" + truck +
              "' has no session with this token here (the server restarted, or the session "
              "ended or was not resumed within its " +
              std::to_string(parts.sessions->resume_grace_seconds()) +
              " s grace); start a new docking");
    case SessionRegistry::ResumeOutcome::kBusy:
      return grpc::Status(grpc::StatusCode::UNAVAILABLE,
                          "resume: the session's previous stream has not let go yet; retry");
  }
  log->emplace_back("resumed", "yes");
  LogEvent("dock_resume", {{"truck", truck}});
  v1::DockSession* info = out->emplace_back().mutable_session();
  info->set_token((*slot)->token);
  info->set_resume_grace_seconds(parts.sessions->resume_grace_seconds());
  info->set_resumed(true);
  std::vector<DockingEvent> resumed;
  (*slot)->session->Resumed(&resumed);
  for (const DockingEvent& event : resumed) out->push_back(DockingEventToProto(event));
  if ((*slot)->trace) (*slot)->trace->Resumed();
  return grpc::Status::OK;
}

// start: a new session, registered for the truck.
grpc::Status Start(const ServiceParts& parts, grpc::ServerContext* context,
                   const v1::DockRequest& request, std::shared_ptr<DockSessionSlot>* slot,
                   std::vector<v1::DockResponse>* out, LogFields* log) {
  StatusOr<DockStartParams> params = PrepareDockStart(request.start(), *parts.options);
  if (!params.ok()) return ToGrpcStatus(params.status());
  const std::string truck = params->truck_id;
  log->emplace_back("truck", truck);
  if (grpc::Status admitted = AdmitTruck(parts, context, "start.truck_id", truck); !admitted.ok())
    return admitted;
  auto created = std::make_shared<DockSessionSlot>();
  created->truck_id = truck;
  created->token = NewSessionToken();
  created->model_name = params->model_name;
  created->client_model = params->client_model;
  created->model = params->model;
  created->calibration = params->calibration;
  created->colour_model = params->colour_model;
  if (parts.options->fleet_page)
    created->trace = std::make_shared<SessionTrace>(
        truck, created->model_name, created->calibration.has_value(), created->model);
  created->session = std::make_unique<DockingSession>(parts.options->docking, params->session);
  // Without mutual TLS nothing says who a client is: one connection may hold
  // only so many sessions (a truck needs one).
  switch (parts.sessions->Register(
      created, context, request.start().replaces_token(), parts.options->tls.mutual(),
      parts.options->tls.mutual() ? 0 : parts.options->limits.max_streams_per_connection)) {
    case SessionRegistry::Outcome::kRegistered:
      break;
    case SessionRegistry::Outcome::kParked:
      return grpc::Status(grpc::StatusCode::ALREADY_EXISTS,
                          "start.truck_id: truck '" + truck +
                              "' has a parked session (its stream broke); resume it, or give "
                              "its token as start.replaces_token to start over, or wait up to " +
                              std::to_string(parts.sessions->resume_grace_seconds()) +
                              " s for it to expire");
    case SessionRegistry::Outcome::kDuplicate:
      return grpc::Status(grpc::StatusCode::ALREADY_EXISTS,
                          "start.truck_id: truck '" + truck +
                              "' already has a Dock stream; end it before opening another");
    case SessionRegistry::Outcome::kFull:
      return grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                          "too many Dock streams (limits.max_streams = " +
                              std::to_string(parts.options->limits.max_streams) + ")");
    case SessionRegistry::Outcome::kConnectionFull:
      parts.metrics->Increment("palletdock_rate_limited_total",
                               {{"rpc", "Dock"}, {"limit", "streams_per_connection"}});
      return grpc::Status(
          grpc::StatusCode::RESOURCE_EXHAUSTED,
          "too many Dock streams on this connection (limits.max_streams_per_connection = " +
              std::to_string(parts.options->limits.max_streams_per_connection) +
              " without mutual TLS); a truck needs one, a gateway for many trucks mutual TLS "
              "or a higher limit");
  }
  LogEvent("dock_start", {{"truck", truck},
                          {"model", created->model_name},
                          {"vision", created->calibration ? "yes" : "no"}});
  *slot = std::move(created);
  v1::DockSession* info = out->emplace_back().mutable_session();
  info->set_token((*slot)->token);
  info->set_resume_grace_seconds(parts.sessions->resume_grace_seconds());
  out->emplace_back().mutable_state()->set_state(v1::DOCK_STATE_LOCALIZING);
  return grpc::Status::OK;
}
}  // namespace

grpc::Status AttachDockStream(const ServiceParts& parts, grpc::ServerContext* context,
                              const v1::DockRequest& request,
                              std::shared_ptr<DockSessionSlot>* slot,
                              std::vector<v1::DockResponse>* out, LogFields* log) {
  if (request.has_resume()) return Resume(parts, context, request, slot, out, log);
  if (!request.has_start())
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                        "start: the first message of a Dock stream must be start (or resume)");
  return Start(parts, context, request, slot, out, log);
}

}  // namespace palletdock::server
