#include "server/dock_handler.h"

#include <optional>
#include <string>
#include <utility>
#include <variant>

#include "proto/convert/docking_adapter.h"
#include "server/dock_attach.h"
#include "server/dock_kind_names.h"
#include "server/dock_localizations.h"

namespace palletdock::server {

void DockHandler::OnStart() { parts().sessions->Opening(context()); }

void DockHandler::Opened() {
  if (opened_) return;
  opened_ = true;
  parts().sessions->Opened(context());
}

void DockHandler::OnRequest(const v1::DockRequest& request) {
  parts().metrics->Increment("palletdock_stream_messages_received_total",
                             {{"kind", KindName(request.kind_case())}});
  if (!slot_) {
    Opened();
    Attach(request);
    return;
  }
  slot_->Touch();
  received_ = std::chrono::steady_clock::now();
  grpc::Status status = AdmitMessage();
  if (status.ok()) {
    CollectDockLocalizations(parts().metrics, slot_.get(), &events_);
    status = Dispatch(request);
  }
  if (!status.ok() || slot_->session->finished() || !call()->writable()) End(status);
}

void DockHandler::OnMalformed() {
  if (!slot_) {
    Opened();
    RpcHandler::OnMalformed();
    return;
  }
  // Bad input, counted and logged as malformed; the docking ends with it.
  log().emplace_back("malformed", "yes");
  End(MalformedRequest("Dock", "palletdock.v1.DockRequest", parts().metrics));
}

void DockHandler::OnReadsDone() {
  if (slot_) {
    End(grpc::Status::OK);
    return;
  }
  Opened();
  Finish(grpc::Status(grpc::StatusCode::CANCELLED,
                      call()->cancelled()->load()
                          ? "stream ended before its start message (or idle timeout before it)"
                          : "stream ended before its start message"));
}

void DockHandler::Attach(const v1::DockRequest& request) {
  std::shared_ptr<DockSessionSlot> slot;
  std::vector<v1::DockResponse> first;
  if (grpc::Status attached = AttachDockStream(parts(), context(), request, &slot, &first, &log());
      !attached.ok()) {
    Finish(attached);
    return;
  }
  slot_ = std::move(slot);
  out_ = std::move(first);
  parts().metrics->AddToGauge("palletdock_dock_streams_active", {}, 1.0);
  SendAnswers();
  if (slot_->session->finished() || !call()->writable()) End(grpc::Status::OK);
}

void DockHandler::SendAnswers(bool control_cycle) {
  for (const DockingEvent& event : events_) {
    out_.push_back(DockingEventToProto(event));
    if (const auto* change = std::get_if<DockingStateChange>(&event))
      LogEvent("dock_state", {{"truck", slot_->truck_id},
                              {"state", DockingStateName(change->state)},
                              {"cause", DockEndCauseName(change->cause)},
                              {"reason", change->reason}});
  }
  if (slot_->trace) slot_->trace->Record(events_);
  events_.clear();
  for (size_t i = 0; i < out_.size(); ++i) {
    std::optional<std::chrono::steady_clock::time_point> cycle_start;
    if (control_cycle && i + 1 == out_.size()) cycle_start = received_;
    // Once the answer has left (on a loop thread): the idle clock and counts.
    Send(out_[i], [slot = slot_, metrics = parts().metrics, kind = KindName(out_[i].kind_case()),
                   cycle_start] {
      slot->Touch();
      metrics->Increment("palletdock_stream_messages_sent_total", {{"kind", kind}});
      if (cycle_start)
        metrics->Observe(
            "palletdock_control_cycle_seconds", {},
            std::chrono::duration<double>(std::chrono::steady_clock::now() - *cycle_start).count());
    });
  }
  out_.clear();
}

void DockHandler::End(grpc::Status status) {
  DockingSession& session = *slot_->session;
  const bool idle = slot_->idle_expired.load();
  const bool broken = !idle && status.ok() && (call()->cancelled()->load() || !call()->writable());
  if (!session.finished() && !broken) {
    if (idle)
      status = grpc::Status(grpc::StatusCode::DEADLINE_EXCEEDED,
                            "idle timeout: nothing read from or written to the truck for " +
                                std::to_string(parts().sessions->idle_timeout_seconds()) + " s");
    DockEndCause cause = DockEndCause::kStreamEnded;
    std::string reason = "stream ended by the truck";
    if (idle) {
      cause = DockEndCause::kIdleTimeout;
      reason = status.error_message();
    } else if (status.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED) {
      cause = DockEndCause::kRateLimited;
      reason = "rate limited: " + status.error_message();
    } else if (!status.ok()) {
      cause = DockEndCause::kBadInput;
      reason = "bad input: " + status.error_message();
    }
    session.Cancel(cause, reason, &events_);
    SendAnswers();
  }
  const std::string state = DockingStateName(session.state());
  if (!broken)
    parts().metrics->Increment(
        "palletdock_dockings_total",
        {{"state", state}, {"cause", idle ? "idle" : DockingsCauseLabel(session.end_cause())}});
  // A parked session keeps no decoded images: they are stale by the resume.
  if (broken) slot_->images.clear();
  log().emplace_back("state", broken ? "parked" : state);
  log().emplace_back("reason", broken ? "stream broke" : session.final_reason());
  parts().metrics->AddToGauge("palletdock_dock_streams_active", {}, -1.0);
  parts().sessions->Detach(*slot_, broken);
  Finish(status);
}

}  // namespace palletdock::server
