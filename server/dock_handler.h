#ifndef PALLETDOCK_SERVER_DOCK_HANDLER_H_
#define PALLETDOCK_SERVER_DOCK_HANDLER_H_

#include <grpcpp/grpcpp.h>
#include <grpcpp/support/sync_stream.h>

#include "core/common/status.h"
#include "core/docking/docking_session.h"
#include "core/model/pallet_model.h"
#include "core/vision/camera_calibration.h"
#include "core/vision/colour_model.h"
#include "palletdock/v1/palletdock_service.grpc.pb.h"
#include "server/dock_session_slot.h"
#include "server/image_memory_budget.h"
#include "server/log.h"
#include "server/metrics_sink.h"
#include "server/parsing_dock_stream.h"
#include "server/rate_limiter.h"
#include "server/server_options.h"
#include "server/session_registry.h"
#include "server/work_pool.h"

namespace palletdock::server {

// What a Dock stream's start message says, validated: what the session
// needs, and what the server keeps beside it for the localizations.
struct DockStartParams {
  std::string truck_id;
  DockingSessionParams session;
  std::shared_ptr<const PalletModel> model;
  std::string model_name;
  bool client_model = false;  // from model_definition
  // The camera's, when the truck streams images.
  std::optional<CameraCalibration> calibration;
  // start.colour_model, else the server's configured model.
  std::shared_ptr<const ColourModel> colour_model;
};

// The start message checked and translated; errors name the field from the
// request's root ("start.pallet_prior.theta: missing").
StatusOr<DockStartParams> PrepareDockStart(const v1::DockStart& start,
                                           const ServerOptions& options);

// An odometry message of the stream checked and translated; errors name the
// field ("odometry.stamp: missing").
StatusOr<Posture> PrepareOdometry(const v1::Odometry& odometry);

// A scan message of the stream checked against `limits` and translated; errors
// name the field ("scan.ranges: ...").
StatusOr<LaserScan> PrepareDockScan(const v1::LaserScan& scan, const RequestLimits& limits);

// An image message of the stream decoded and checked against the stream's
// calibration (its size must be the calibration's) and `limits`; errors name
// the field ("image.image: 320 x 240 pixels, but start.calibration ...").
// The size its header states is checked before decoding, and with a
// `budget` the decoded bytes are reserved from it first: when they do not
// fit, the image is dropped (an answer without `bgr`), not an error.
StatusOr<StampedImage> PrepareDockImage(const v1::DockImage& image,
                                        const std::optional<CameraCalibration>& calibration,
                                        const RequestLimits& limits,
                                        ImageMemoryBudget* budget = nullptr);

// Decoded images a session keeps (at most 4, fewer for large images so that
// they fit limits.max_session_image_bytes; at least 1).
size_t ImagesKept(const CameraCalibration& calibration, const RequestLimits& limits);

// The Dock RPC for one truck. The stream's own thread reads the truck's
// messages in order and answers each odometry update at once; the
// localizations run on the work pool, and their answers are picked up by the
// stream thread with the next message it reads, so only that thread ever
// writes to the stream (at sensor rate the next message is milliseconds away).
// The session outlives a broken stream in the registry, parked for the
// resume grace; a resume attaches it to the new stream where it was.
class DockHandler {
 public:
  // All must outlive the handler.
  DockHandler(const ServerOptions* options, WorkPool* pool, SessionRegistry* sessions,
              TruckLimits* truck_limits, MetricsSink* metrics);

  // A message that does not parse ends the stream INVALID_ARGUMENT, counted
  // in palletdock_malformed_requests_total{rpc="Dock"} and logged
  // malformed=yes (the docking ends as on other bad input).
  grpc::Status Handle(grpc::ServerContext* context, ParsingDockStream* stream,
                      LogFields* log) const;

 private:
  // The truck may open a stream (certificate identity, rate limit).
  grpc::Status Admit(grpc::ServerContext* context, const std::string& field,
                     const std::string& truck) const;
  // The first message: a new session (start) or a parked one taken over
  // (resume); `out` receives the first answers.
  grpc::Status Attach(grpc::ServerContext* context, const v1::DockRequest& request,
                      std::shared_ptr<DockSessionSlot>* slot, std::vector<v1::DockResponse>* out,
                      LogFields* log) const;

  // One attached stream: its messages, one method per kind.
  class Stream;

  const ServerOptions* options_;
  WorkPool* pool_;
  SessionRegistry* sessions_;
  TruckLimits* truck_limits_;
  MetricsSink* metrics_;
  // Decoded images of every stream (limits.max_image_memory_bytes).
  mutable ImageMemoryBudget image_budget_;
};

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_DOCK_HANDLER_H_
