#ifndef PALLETDOCK_SERVER_DOCK_HANDLER_H_
#define PALLETDOCK_SERVER_DOCK_HANDLER_H_

#include <grpcpp/grpcpp.h>

#include <chrono>
#include <memory>
#include <vector>

#include "core/docking/docking_session.h"
#include "palletdock/v1/palletdock_service.pb.h"
#include "server/dock_message_checks.h"
#include "server/dock_session_slot.h"
#include "server/dock_start_checks.h"
#include "server/rpc_handler.h"

namespace palletdock::server {

// The Dock RPC for one truck, one handler per stream. The first message
// attaches the stream to a session (AttachDockStream: a start or a resume);
// then each message is handed to the method of its kind (one per kind, in
// dock_stream_messages.cc), which answers an odometry update at once with a
// command and queues the session's localizations on the work pool
// (dock_localizations.h). A message that does not parse ends the stream
// INVALID_ARGUMENT, counted in palletdock_malformed_requests_total{rpc="Dock"}
// and logged malformed=yes (the docking ends as on other bad input). The
// session outlives a broken stream in the registry, parked for the resume
// grace; a resume attaches it to the new stream where it was.
class DockHandler final : public RpcHandler<v1::DockRequest, v1::DockResponse> {
 public:
  DockHandler(const ServiceParts& parts, RpcCall* call) : RpcHandler("Dock", parts, call) {}

  void OnReadsDone() override;

 protected:
  // A stream is admitted by its truck, at its first message.
  grpc::Status Admit() override { return grpc::Status::OK; }
  void OnStart() override;
  void OnRequest(const v1::DockRequest& request) override;
  void OnMalformed() override;

 private:
  // The first message: the stream attached to its session, or ended.
  void Attach(const v1::DockRequest& request);
  // The truck's stream_messages rate limit.
  grpc::Status AdmitMessage() const;
  // A kind's method returns a status other than OK to end the stream with it.
  grpc::Status Dispatch(const v1::DockRequest& request);
  grpc::Status OnOdometry(const v1::Odometry& odometry);
  grpc::Status OnScan(const v1::LaserScan& message);
  grpc::Status OnImage(const v1::DockImage& message);
  grpc::Status OnCancel(const v1::DockCancel& cancel);
  // Writes the session's events and the answers waiting, in order. With
  // `control_cycle`, the time from the message's arrival until the last
  // answer left goes to palletdock_control_cycle_seconds.
  void SendAnswers(bool control_cycle = false);
  // Ends the stream with `status`, leaving the session as it should be: a
  // stream that broke (the network, or the call cancelled) parks it for a
  // resume, even a finished one whose end the truck may not have heard; bad
  // input, an idle stream and the truck closing its side end the docking.
  void End(grpc::Status status);
  // The first read is over (the registry's watch of silent streams ends).
  void Opened();

  std::shared_ptr<DockSessionSlot> slot_;           // null until attached
  std::vector<v1::DockResponse> out_;               // answers to write, in order
  std::vector<DockingEvent> events_;                // the session's, written after out_
  std::chrono::steady_clock::time_point received_;  // of the message being handled
  bool opened_ = false;
  bool dropped_logged_ = false;
};

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_DOCK_HANDLER_H_
