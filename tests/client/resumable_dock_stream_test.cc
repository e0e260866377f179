// The client library's stale-path rule against an in-process Dock server
// that sends commands of the current path, of another path and of none.
#include "client/lib/resumable_dock_stream.h"

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <memory>
#include <vector>

namespace palletdock {
namespace {

constexpr std::uint64_t kPath = 7001;

v1::DockResponse Command(std::uint64_t sequence, std::uint64_t path_id, double speed) {
  v1::DockResponse response;
  response.mutable_command()->set_sequence(sequence);
  response.mutable_command()->set_path_id(path_id);
  response.mutable_command()->set_speed(speed);
  response.mutable_command()->set_curvature(0.2);
  return response;
}

// Answers a start with its session and state, a path, then a scripted
// sequence of commands: the current path's, another path's, none, and the
// current path's again.
class ScriptedDock final : public v1::Palletdock::Service {
 public:
  grpc::Status Dock(grpc::ServerContext*,
                    grpc::ServerReaderWriter<v1::DockResponse, v1::DockRequest>* stream) override {
    v1::DockRequest request;
    if (!stream->Read(&request) || !request.has_start())
      return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "start");
    std::vector<v1::DockResponse> script(3);
    script[0].mutable_session()->set_token("t");
    script[1].mutable_state()->set_state(v1::DOCK_STATE_FOLLOWING);
    script[2].mutable_path();
    script[2].set_path_id(kPath);
    script.push_back(Command(1, kPath, 0.5));
    script.push_back(Command(2, kPath + 1, 0.5));  // a path this truck was never given
    script.push_back(Command(3, 0, 0.3));          // no path at all
    script.push_back(Command(4, kPath, 0.4));
    for (const v1::DockResponse& r : script) stream->Write(r);
    return grpc::Status::OK;
  }
};

TEST(ResumableDockStreamTest, CommandsOfAnyOtherPathThanTheCurrentOneDoNotMove) {
  ScriptedDock service;
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
  builder.RegisterService(&service);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  ASSERT_NE(port, 0);
  client::PalletdockClient client("127.0.0.1:" + std::to_string(port));
  v1::DockStart start;
  start.set_truck_id("t1");
  std::unique_ptr<client::ResumableDockStream> stream;
  v1::DockResponse response;
  ASSERT_TRUE(client::ResumableDockStream::Open(&client, start, {}, &stream, &response).ok());
  EXPECT_EQ(stream->token(), "t");
  EXPECT_TRUE(response.has_state());
  std::vector<double> speeds, curvatures;
  while (stream->Read(&response)) {
    if (!response.has_command()) continue;
    speeds.push_back(response.command().speed());
    curvatures.push_back(response.command().curvature());
  }
  EXPECT_EQ(stream->current_path_id(), kPath);
  EXPECT_EQ(speeds, (std::vector<double>{0.5, 0.0, 0.0, 0.4}));
  EXPECT_EQ(curvatures, (std::vector<double>{0.2, 0.0, 0.0, 0.2}));
  EXPECT_EQ(stream->stale_commands_dropped(), 2);
  // The stream ended with OK: over, not broken, nothing to reconnect.
  EXPECT_FALSE(stream->link_broken());
  EXPECT_TRUE(stream->Finish().ok());
  EXPECT_EQ(stream->Reconnect(&response).error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  server->Shutdown();
}

}  // namespace
}  // namespace palletdock
