// localize_and_dock SERVER REQUEST_JSON: a WMS's question, then a truck's
// docking, through the installed C++ client (find_package(palletdock)).
//
// 1. Localize: where is the pallet in the scans of the request file (a
//    LocalizeRequest in protobuf JSON, as palletctl simulate-scan writes it)?
// 2. Dock: one ResumableDockStream from where the truck stands to the forks
//    in, the pallet prior being the pose just found. The truck here is an
//    ideal one that drives exactly the commanded speed and curvature, and its
//    LIDAR "sees" the request's scans while it stands; a real truck sends its
//    live scans and odometry instead. A broken link is mended by Reconnect,
//    which resumes the session with its token.
//
// Prints "localized x y theta", the state changes, and "final STATE x y
// theta"; exits 0 when docked.
#include <google/protobuf/util/json_util.h>
#include <grpcpp/grpcpp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>

#include "client/lib/palletdock_client.h"
#include "client/lib/resumable_dock_stream.h"

namespace v1 = palletdock::v1;
using palletdock::client::PalletdockClient;
using palletdock::client::ResumableDockStream;

namespace {

constexpr double kOdometryPeriod = 0.02;  // s, 50 Hz
constexpr double kScanPeriod = 0.04;      // s, 25 Hz
constexpr double kMaxSeconds = 120.0;     // truck time before giving up

bool ReadRequest(const std::string& path, v1::LocalizeRequest* request) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  if (!in) {
    std::fprintf(stderr, "%s: cannot read\n", path.c_str());
    return false;
  }
  const auto status = google::protobuf::util::JsonStringToMessage(text.str(), request);
  if (!status.ok()) {
    std::fprintf(stderr, "%s: %s\n", path.c_str(), std::string(status.message()).c_str());
    return false;
  }
  return true;
}

// The ideal truck: the control point moves along an arc of the commanded
// curvature at the commanded speed.
void Drive(const v1::DockCommand& command, double dt, v1::Posture* posture) {
  const double distance = command.speed() * dt;
  const double theta = posture->theta() + 0.5 * command.curvature() * distance;
  posture->set_x(posture->x() + distance * std::cos(theta));
  posture->set_y(posture->y() + distance * std::sin(theta));
  posture->set_theta(posture->theta() + command.curvature() * distance);
  posture->set_kappa(command.curvature());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: localize_and_dock HOST:PORT REQUEST_JSON\n");
    return 2;
  }
  PalletdockClient client(argv[1]);

  // 1. Localize.
  v1::LocalizeCall call;
  if (!ReadRequest(argv[2], call.mutable_request())) return 2;
  v1::LocalizeReply reply;
  grpc::Status status = client.Localize(call, &reply, /*timeout_seconds=*/10.0);
  if (!status.ok()) {
    std::fprintf(stderr, "Localize: %s\n",
                 palletdock::client::DescribeCallError(status, argv[1]).c_str());
    return 1;
  }
  if (!reply.result().accepted() || reply.result().pallets_size() == 0) {
    std::fprintf(stderr, "no pallet: %s\n", reply.result().reason().c_str());
    return 1;
  }
  const v1::Pose2D& pallet = reply.result().pallets(0).pose();
  std::printf("localized %.3f %.3f %.3f\n", pallet.x(), pallet.y(), pallet.theta());

  // 2. Dock, the pallet prior being that pose.
  v1::DockStart start;
  start.set_truck_id("example-truck");
  *start.mutable_pallet_prior() = pallet;
  start.mutable_search()->set_radius(0.3);
  start.mutable_search()->set_angle(0.3);
  if (call.request().has_model()) start.set_model(call.request().model());
  std::unique_ptr<ResumableDockStream> stream;
  v1::DockResponse response;
  status = ResumableDockStream::Open(&client, start, {}, &stream, &response);
  if (!status.ok()) {
    std::fprintf(stderr, "Dock: %s\n",
                 palletdock::client::DescribeCallError(status, argv[1]).c_str());
    return 1;
  }

  v1::Posture posture;  // the control point in the odometry frame, all four fields required
  posture.set_x(0.0);
  posture.set_y(0.0);
  posture.set_theta(0.0);
  posture.set_kappa(0.0);
  v1::DockState state = v1::DOCK_STATE_LOCALIZING;
  double now = 0.0, next_scan = 0.0;
  std::uint64_t sequence = 0;
  int scan_index = 0;
  while (now < kMaxSeconds && state != v1::DOCK_STATE_DOCKED && state != v1::DOCK_STATE_ABORTED) {
    v1::DockRequest request;
    bool sent = true;
    if (state == v1::DOCK_STATE_LOCALIZING && now >= next_scan) {
      // While it stands the truck sees what the request file holds.
      *request.mutable_scan() = call.request().scans(scan_index++ % call.request().scans_size());
      request.mutable_scan()->set_stamp(now);
      sent = stream->Send(request);
      next_scan += kScanPeriod;
    }
    request.Clear();
    request.mutable_odometry()->set_stamp(now);
    *request.mutable_odometry()->mutable_posture() = posture;
    request.mutable_odometry()->set_sequence(++sequence);
    sent = sent && stream->Send(request);
    // Exactly one command answers each odometry update; state changes,
    // localizations and the path may come before it.
    bool commanded = false;
    while (sent && !commanded && stream->Read(&response)) {
      if (response.has_state()) {
        state = response.state().state();
        std::printf("state %s %s\n", v1::DockState_Name(state).c_str(),
                    response.state().reason().c_str());
      } else if (response.has_command() && response.command().sequence() == sequence) {
        Drive(response.command(), kOdometryPeriod, &posture);
        commanded = true;
      }
    }
    if (!commanded) {
      if (!stream->link_broken()) break;  // the stream is over
      status = stream->Reconnect(&response);
      if (!status.ok()) {
        std::fprintf(stderr, "Dock: %s\n",
                     palletdock::client::DescribeCallError(status, argv[1]).c_str());
        return 1;
      }
      std::printf("resumed\n");
    }
    now += kOdometryPeriod;
    // A quarter of real time: the server meters each stream's messages.
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  // Read to the end of the stream (the server ends it after DOCKED).
  stream->CloseSend();
  while (stream->Read(&response)) {
  }
  status = stream->Finish();
  std::printf("final %s %.3f %.3f %.3f\n", v1::DockState_Name(state).c_str(), posture.x(),
              posture.y(), posture.theta());
  if (!status.ok() && state != v1::DOCK_STATE_DOCKED) {
    std::fprintf(stderr, "Dock: %s\n",
                 palletdock::client::DescribeCallError(status, argv[1]).c_str());
  }
  return state == v1::DOCK_STATE_DOCKED ? 0 : 1;
}
