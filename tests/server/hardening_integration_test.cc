// Faults that took palletdockd down or let one client hurt every other truck
// (issue 15), each against the server started as a user starts it: the
// metrics listener's unknown paths and junk, SIGTERM with work in flight,
// huge client models, Dock images, busy ports and bad addresses, echoed
// names, malformed protobuf, Dock start validation and parked sessions.
#include <arpa/inet.h>
#include <grpcpp/generic/generic_stub.h>
#include <grpcpp/impl/codegen/client_unary_call.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <future>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <thread>
#include <vector>

#include "client/lib/palletdock_client.h"
#include "core/geometry/angle.h"
#include "proto/convert/calibration_adapter.h"
#include "proto/convert/localize_adapter.h"
#include "proto/convert/pose_adapter.h"
#include "tests/server/long_call.h"
#include "tests/server/server_process.h"
#include "tests/support/temp_dir.h"

namespace palletdock {
namespace {

using testing::LongCall;
using testing::MetricsText;
using testing::MetricSum;
using testing::RunCommand;
using testing::ServerProcess;

double Metric(const ServerProcess& server, const std::string& name,
              const std::vector<std::string>& labels = {}) {
  return MetricSum(MetricsText(server.metrics_port()), name, labels);
}

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// The raw bytes `request` gets from 127.0.0.1:port ("" when none).
std::string HttpExchange(int port, const std::string& request) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<uint16_t>(port));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  timeval timeout{3, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof(timeout));
  std::string answer;
  if (connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) == 0) {
    (void)!write(fd, request.data(), request.size());
    char buffer[4096];
    for (ssize_t n; (n = read(fd, buffer, sizeof(buffer))) > 0;) answer.append(buffer, n);
  }
  close(fd);
  return answer;
}

// A quick call: few beams in a small window.
v1::LocalizeCall QuickCall() {
  v1::LocalizeCall call = LongCall();
  call.mutable_request()->mutable_search()->set_radius(0.2);
  call.mutable_request()->mutable_scans(0)->mutable_ranges()->Truncate(500);
  return call;
}

// `count` blocks of 0.1 x 0.1 m in rows over depth x width metres, front
// face at x = 0.
v1::PalletModel BlockModel(const std::string& name, int count, double depth, double width) {
  v1::PalletModel model;
  model.set_name(name);
  model.set_symmetric_half_turn(false);
  const int per_row = std::max(1, static_cast<int>(std::ceil(std::sqrt(count * width / depth))));
  const int rows = (count + per_row - 1) / per_row;
  for (int i = 0; i < count; ++i) {
    v1::PalletBlock* b = model.add_blocks();
    const int row = i / per_row, column = i % per_row;
    b->set_x(0.05 + (rows > 1 ? row * (depth - 0.1) / (rows - 1) : 0.0));
    b->set_y(per_row > 1 ? -0.5 * width + 0.05 + column * (width - 0.1) / (per_row - 1) : 0.0);
    b->set_depth(0.1);
    b->set_width(0.1);
  }
  return model;
}

// A call on `model` whose search region holds enough points that the
// localizer builds the model's distance field.
v1::LocalizeCall CallWithModel(const v1::PalletModel& model) {
  v1::LocalizeCall call = LongCall();
  call.mutable_request()->mutable_search()->set_radius(0.3);
  call.mutable_request()->mutable_search()->set_angle(0.3);
  call.mutable_request()->clear_model();
  *call.mutable_model_definition() = model;
  return call;
}

v1::DockStart StartFor(const std::string& truck) {
  v1::DockStart start;
  start.set_truck_id(truck);
  *start.mutable_pallet_prior() = PoseToProto({3.0, 0.4, 0.1});
  return start;
}

client::BackoffOptions Once() {
  client::BackoffOptions once;
  once.max_attempts = 1;
  return once;
}

std::string WriteConfig(const std::string& name, const std::string& json) {
  const std::string path = (ProcessTempDir() / name).string();
  std::ofstream(path) << json;
  return path;
}

TEST(HardeningTest, MetricsListenerAnswersEveryPathAndJunkAndStaysUp) {
  ServerProcess server;
  std::string error;
  ASSERT_TRUE(server.Start({}, &error)) << error;
  const int port = server.metrics_port();
  // A browser's first two requests killed the server (SIGSEGV). "/" is now the
  // fleet page (docs/operations.md); "/%00" is refused (issue 26, see
  // fault_table_integration_test.cc).
  for (const char* path : {"/"}) {
    const std::string answer =
        HttpExchange(port, std::string("GET ") + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n");
    EXPECT_EQ(answer.rfind("HTTP/1.1 200", 0), 0u) << path << ": " << answer;
    EXPECT_NE(answer.find("text/html"), std::string::npos) << path << ": " << answer;
  }
  for (const char* path : {"/favicon.ico", "/metrics/extra", "/../../etc/passwd"}) {
    const std::string answer =
        HttpExchange(port, std::string("GET ") + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n");
    EXPECT_EQ(answer.rfind("HTTP/1.1 404", 0), 0u) << path << ": " << answer;
  }
  EXPECT_EQ(
      HttpExchange(port, "POST /metrics HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: 0\r\n\r\n")
          .rfind("HTTP/1.1 405", 0),
      0u);
  // Junk: refused or closed, never a crash.
  for (const std::string& junk :
       {std::string("GARBAGE\r\n\r\n"), std::string("\x00\x01\xff\r\n\r\n", 7),
        std::string("GET * HTTP/1.1\r\n\r\n"), std::string(20000, 'A') + "\r\n\r\n",
        std::string("GET / HTTP/9.9\r\n\r\n")}) {
    const std::string answer = HttpExchange(port, junk);
    EXPECT_TRUE(answer.empty() || answer.find(" 400 ") != std::string::npos ||
                answer.find(" 404 ") != std::string::npos ||
                answer.find(" 505 ") != std::string::npos)
        << answer;
  }
  EXPECT_GT(Metric(server, "palletdock_build_info"), 0.0);
  EXPECT_EQ(server.Stop(SIGTERM, 15.0), 0);
}

TEST(HardeningTest, SigtermWithLocalizationsRunningPastTheDrainExitsCleanly) {
  ServerProcess server;
  std::string error;
  ASSERT_TRUE(server.Start({"--workers", "2", "--drain-seconds", "0.1"}, &error)) << error;
  client::PalletdockClient client(server.address());
  ASSERT_TRUE(client.WaitForConnected(5.0));
  // SIGTERM comes 0.2 s after the calls and the drain ends 0.1 s later, well
  // inside even a fast localizer's time for LongCall (the faster localizer
  // finished some calls inside the former 0.5 + 0.3 s on an idle machine).
  // Two running (one per worker), two waiting in the queue: all outlive the
  // drain. gRPC aborted the process (SIGABRT in grpc_cq_begin_op) when their
  // answers came after the work queue had been shut down.
  std::vector<std::future<grpc::Status>> calls;
  for (int i = 0; i < 4; ++i) {
    calls.push_back(std::async(std::launch::async, [&client] {
      v1::LocalizeReply reply;
      return client.Localize(LongCall(), &reply, 60.0);
    }));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const auto stopping = std::chrono::steady_clock::now();
  EXPECT_EQ(server.Stop(SIGTERM, 30.0), 0) << server.Log();
  EXPECT_LT(SecondsSince(stopping), 10.0);
  for (auto& call : calls) EXPECT_FALSE(call.get().ok());
}

TEST(HardeningTest, HugeClientModelsAreRefusedBeforeAnyWork) {
  ServerProcess server;
  std::string error;
  ASSERT_TRUE(server.Start({"--workers", "1"}, &error)) << error;
  client::PalletdockClient client(server.address());
  ASSERT_TRUE(client.WaitForConnected(5.0));
  struct Case {
    v1::PalletModel model;
    std::string expected;  // in the message
  };
  const std::vector<Case> cases = {
      // Issue rows 3 and 4: 75 MB fields over 15 x 30 m, a 40 s build.
      {BlockModel("wide", 3, 9.5, 19.0), "limits.max_model_extent"},
      {BlockModel("many", 400, 9.5, 19.0), "limits.max_model_blocks"},
      // Row 13: 10^5 blocks, an O(n^2) overlap check of seconds.
      {BlockModel("huge", 100000, 9.5, 19.0), "limits.max_model_blocks"},
  };
  for (const Case& c : cases) {
    v1::LocalizeReply reply;
    const auto started = std::chrono::steady_clock::now();
    const grpc::Status status = client.Localize(CallWithModel(c.model), &reply, 20.0);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << c.model.name();
    EXPECT_NE(status.error_message().find(c.expected), std::string::npos) << status.error_message();
    EXPECT_EQ(status.error_message().rfind("model_definition.blocks", 0), 0u)
        << status.error_message();
    EXPECT_LT(SecondsSince(started), 2.0) << c.model.name();
  }
  EXPECT_EQ(server.Stop(SIGTERM, 15.0), 0);
}

TEST(HardeningTest, LongModelBuildSeesItsCancelAndHoldsUpNoOtherCall) {
  // Limits raised so that a model may need a build of tens of seconds (the
  // issue's 400 blocks over 15 x 19 m): the build must stop at the deadline
  // and, meanwhile, other calls and health must keep answering.
  const std::string config =
      WriteConfig("big_models.json",
                  R"({"limits": {"max_model_blocks": 1000, "max_model_extent": 20,
                     "max_distance_field_bytes": 2000000000}})");
  ServerProcess server;
  std::string error;
  ASSERT_TRUE(server.Start({"--workers", "2", "--config", config}, &error)) << error;
  client::PalletdockClient client(server.address());
  ASSERT_TRUE(client.WaitForConnected(5.0));
  auto big = std::async(std::launch::async, [&client] {
    v1::LocalizeReply reply;
    return client.Localize(CallWithModel(BlockModel("slow", 400, 9.5, 19.0)), &reply, 1.5);
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  // Another truck's call on the built-in model: it waited for the whole
  // build under the cache's global mutex before.
  const auto started = std::chrono::steady_clock::now();
  v1::LocalizeReply reply;
  EXPECT_TRUE(client.Localize(QuickCall(), &reply, 20.0).ok());
  EXPECT_LT(SecondsSince(started), 3.0);
  bool serving = false;
  const auto asked = std::chrono::steady_clock::now();
  EXPECT_TRUE(client.CheckHealth(&serving, 5.0).ok());
  EXPECT_LT(SecondsSince(asked), 0.5);
  EXPECT_EQ(big.get().error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
  // The build stopped at the cancel: the worker is free again at once.
  const auto after = std::chrono::steady_clock::now();
  EXPECT_TRUE(client.Localize(QuickCall(), &reply, 20.0).ok());
  EXPECT_TRUE(client.Localize(QuickCall(), &reply, 20.0).ok());
  EXPECT_LT(SecondsSince(after), 3.0);
  // ...and its search ends as cancelled soon after the deadline, not after
  // the whole build.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  double cancelled = 0.0;
  while (std::chrono::steady_clock::now() < deadline &&
         (cancelled = Metric(server, "palletdock_localizations_total",
                             {"outcome=\"cancelled\"", "model=\"model_definition\""})) < 1.0)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(cancelled, 1.0) << server.Log();
  EXPECT_EQ(server.Stop(SIGTERM, 15.0), 0);
}

TEST(HardeningTest, DistanceFieldCacheStaysWithinItsBudget) {
  // Fields of 3 x 3 m models are ~2 MB each: a 5 MB cache keeps two.
  const std::string config =
      WriteConfig("small_cache.json", R"({"limits": {"distance_field_cache_bytes": 5000000}})");
  ServerProcess server;
  std::string error;
  ASSERT_TRUE(server.Start({"--config", config}, &error)) << error;
  client::PalletdockClient client(server.address());
  ASSERT_TRUE(client.WaitForConnected(5.0));
  for (int i = 0; i < 6; ++i) {
    v1::LocalizeReply reply;
    // Models that differ in geometry, not only in name.
    EXPECT_TRUE(
        client
            .Localize(CallWithModel(BlockModel("m" + std::to_string(i), 4, 2.5 + 0.05 * i, 2.9)),
                      &reply, 30.0)
            .ok());
  }
  const double cached = Metric(server, "palletdock_distance_field_cache_bytes");
  EXPECT_GT(cached, 1e6);
  EXPECT_LE(cached, 5e6);
  EXPECT_EQ(server.Stop(SIGTERM, 15.0), 0);
}

TEST(HardeningTest, SecondServerOnABusyPortAndBadAddressesAreRefusedClearly) {
  ServerProcess first;
  std::string error;
  ASSERT_TRUE(first.Start({}, &error)) << error;
  std::string out;
  // gRPC's SO_REUSEPORT let a second server share the port.
  EXPECT_NE(RunCommand(std::string("timeout 20 ") + PALLETDOCKD_PATH + " --listen " +
                           first.address() + " --metrics 127.0.0.1:0 2>&1",
                       &out),
            0);
  EXPECT_NE(out.find("listen (--listen): cannot listen on " + first.address()), std::string::npos)
      << out;
  EXPECT_NE(RunCommand(std::string("timeout 20 ") + PALLETDOCKD_PATH +
                           " --listen 127.0.0.1:0 --metrics 127.0.0.1:" +
                           std::to_string(first.metrics_port()) + " 2>&1",
                       &out),
            0);
  EXPECT_NE(out.find("metrics (--metrics): cannot listen on"), std::string::npos) << out;
  EXPECT_EQ(first.Stop(SIGTERM, 15.0), 0);
  // A host without a port listened on 443.
  EXPECT_EQ(
      RunCommand(std::string("timeout 20 ") + PALLETDOCKD_PATH + " --listen 127.0.0.1 2>&1", &out),
      2);
  EXPECT_NE(out.find("--listen"), std::string::npos) << out;
  EXPECT_NE(out.find("no port"), std::string::npos) << out;
  EXPECT_EQ(
      RunCommand(std::string("timeout 20 ") + PALLETDOCKD_PATH + " --listen 127.0.0.1:99999 2>&1",
                 &out),
      2);
}

TEST(HardeningTest, EchoedNamesAreCappedAndSanitised) {
  ServerProcess server;
  std::string error;
  ASSERT_TRUE(server.Start({}, &error)) << error;
  client::PalletdockClient client(server.address());
  ASSERT_TRUE(client.WaitForConnected(5.0));
  v1::LocalizeCall call = QuickCall();
  std::string name(1 << 20, 'n');
  name[100] = '\0';
  name[101] = '\x1b';
  call.mutable_request()->set_model(name);
  v1::LocalizeReply reply;
  grpc::Status status = client.Localize(call, &reply, 20.0);
  // Not RESOURCE_EXHAUSTED "metadata size exceeds limit" (busy, retry).
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_LT(status.error_message().size(), 1024u);
  EXPECT_EQ(status.error_message().find('\0'), std::string::npos);
  EXPECT_EQ(status.error_message().find('\x1b'), std::string::npos);
  v1::PalletModel model = BlockModel(std::string(8192, 'x'), 1, 0.1, 0.1);
  status = client.Localize(CallWithModel(model), &reply, 20.0);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(status.error_message().rfind("model_definition.name: 8192 characters", 0), 0u)
      << status.error_message();
  EXPECT_EQ(server.Stop(SIGTERM, 15.0), 0);
  // The log line of the 1 MB name is whole (not cut at the NUL) and short.
  const std::string log = server.Log();
  const size_t line_start = log.find("request.model: 'nnnn");
  ASSERT_NE(line_start, std::string::npos);
  const size_t line_end = log.find('\n', line_start);
  EXPECT_NE(log.find("code=INVALID_ARGUMENT", log.rfind('\n', line_start)), std::string::npos);
  EXPECT_LT(line_end - line_start, 4096u);
  EXPECT_EQ(log.find('\0'), std::string::npos);
}

TEST(HardeningTest, MalformedRequestsAreCountedLoggedAndInvalidArgument) {
  ServerProcess server;
  std::string error;
  ASSERT_TRUE(server.Start({}, &error)) << error;
  auto channel = grpc::CreateChannel(server.address(), grpc::InsecureChannelCredentials());
  const std::string junk = "\xff\xff\xff\xff\x0f";
  for (const char* rpc : {"Localize", "PlanPath"}) {
    grpc::Slice slice(junk);
    grpc::ByteBuffer request(&slice, 1), response;
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    const grpc::Status status =
        grpc::internal::BlockingUnaryCall<grpc::ByteBuffer, grpc::ByteBuffer>(
            channel.get(),
            grpc::internal::RpcMethod((std::string("/palletdock.v1.Palletdock/") + rpc).c_str(),
                                      grpc::internal::RpcMethod::NORMAL_RPC),
            &context, request, &response);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << rpc;
    EXPECT_NE(status.error_message().find(std::string("palletdock.v1.") + rpc + "Call"),
              std::string::npos)
        << status.error_message();
    const std::string rpc_label = std::string("rpc=\"") + rpc + "\"";
    EXPECT_EQ(Metric(server, "palletdock_requests_total", {rpc_label, "code=\"INVALID_ARGUMENT\""}),
              1.0)
        << rpc;
    EXPECT_EQ(Metric(server, "palletdock_malformed_requests_total", {rpc_label}), 1.0) << rpc;
  }
  EXPECT_EQ(server.Stop(SIGTERM, 15.0), 0);
  const std::string log = server.Log();
  EXPECT_NE(log.find("rpc=Localize"), std::string::npos);
  EXPECT_NE(log.find("rpc=PlanPath"), std::string::npos);
  EXPECT_NE(log.find("malformed=yes"), std::string::npos);
}

// A Dock stream's message that is not a DockRequest, first or after a
// good start: the stream ends INVALID_ARGUMENT naming the message, counted
// and logged as malformed (it used to end as if the truck had closed it).
TEST(HardeningTest, MalformedDockMessagesAreCountedLoggedAndInvalidArgument) {
  ServerProcess server;
  std::string error;
  ASSERT_TRUE(server.Start({}, &error)) << error;
  auto channel = grpc::CreateChannel(server.address(), grpc::InsecureChannelCredentials());
  const grpc::internal::RpcMethod dock("/palletdock.v1.Palletdock/Dock",
                                       grpc::internal::RpcMethod::BIDI_STREAMING);
  auto bytes_of = [](const std::string& text) {
    grpc::Slice slice(text);
    return grpc::ByteBuffer(&slice, 1);
  };
  v1::DockRequest start;
  *start.mutable_start() = StartFor("t-malformed");
  for (const bool after_start : {false, true}) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(20));
    std::unique_ptr<grpc::ClientReaderWriter<grpc::ByteBuffer, grpc::ByteBuffer>> stream(
        grpc::internal::ClientReaderWriterFactory<grpc::ByteBuffer, grpc::ByteBuffer>::Create(
            channel.get(), dock, &context));
    grpc::ByteBuffer response;
    if (after_start) {
      ASSERT_TRUE(stream->Write(bytes_of(start.SerializeAsString())));
      ASSERT_TRUE(stream->Read(&response));  // the session
    }
    ASSERT_TRUE(stream->Write(bytes_of("\xff\xff\xff\xff\x0f")));
    stream->WritesDone();
    while (stream->Read(&response)) {
    }
    const grpc::Status status = stream->Finish();
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << after_start;
    EXPECT_NE(status.error_message().find("palletdock.v1.DockRequest"), std::string::npos)
        << status.error_message();
  }
  EXPECT_EQ(Metric(server, "palletdock_malformed_requests_total", {"rpc=\"Dock\""}), 2.0);
  EXPECT_EQ(
      Metric(server, "palletdock_requests_total", {"rpc=\"Dock\"", "code=\"INVALID_ARGUMENT\""}),
      2.0);
  // The docking that had started ended (as on bad input), not parked for a resume.
  EXPECT_EQ(Metric(server, "palletdock_dockings_total", {}), 1.0);
  EXPECT_EQ(server.Stop(SIGTERM, 15.0), 0);
  const std::string log = server.Log();
  size_t lines = 0;
  for (size_t at = log.find("rpc=Dock"); at != std::string::npos;
       at = log.find("rpc=Dock", at + 1)) {
    const std::string line = log.substr(at, log.find('\n', at) - at);
    if (line.find("malformed=yes") != std::string::npos) ++lines;
  }
  EXPECT_EQ(lines, 2u) << log;
}

TEST(HardeningTest, DockStartIsValidatedAsFullyAsLocalize) {
  ServerProcess server;
  std::string error;
  ASSERT_TRUE(server.Start({}, &error)) << error;
  client::PalletdockClient client(server.address());
  std::unique_ptr<client::DockStream> stream;
  v1::DockResponse first;
  v1::DockStart start = StartFor("t-radius");
  start.mutable_search()->set_radius(1e300);
  grpc::Status status = client.OpenDock(start, Once(), &stream, &first);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(status.error_message().rfind("start.search.radius", 0), 0u) << status.error_message();
  start = StartFor("t-prior");
  *start.mutable_pallet_prior() = PoseToProto({1e6, 0.0, 0.0});
  status = client.OpenDock(start, Once(), &stream, &first);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(status.error_message().rfind("start.pallet_prior.x", 0), 0u) << status.error_message();
  start = StartFor("t-model");
  *start.mutable_model_definition() = BlockModel("many", 400, 2.0, 2.0);
  status = client.OpenDock(start, Once(), &stream, &first);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(status.error_message().rfind("start.model_definition.blocks", 0), 0u)
      << status.error_message();
  EXPECT_EQ(server.Stop(SIGTERM, 15.0), 0);
}

TEST(HardeningTest, OnlyItsOwnTruckEndsAParkedSession) {
  ServerProcess server;
  std::string error;
  ASSERT_TRUE(server.Start({"--dock-resume-grace", "30"}, &error)) << error;
  client::PalletdockClient truck(server.address());
  client::PalletdockClient other(server.address(), {}, client::Connection::kOwn);
  std::unique_ptr<client::DockStream> stream;
  v1::DockResponse first;
  ASSERT_TRUE(truck.OpenDock(StartFor("t1"), Once(), &stream, &first).ok());
  const std::string token = stream->session().token();
  stream->Cancel();  // the network broke: the session is parked
  v1::DockResponse response;
  while (stream->Read(&response)) {
  }
  stream->Finish();
  stream.reset();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  // Another client names the truck: refused, the session stays.
  std::unique_ptr<client::DockStream> intruder;
  v1::DockStart start = StartFor("t1");
  grpc::Status status = other.OpenDock(start, Once(), &intruder, &first);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::ALREADY_EXISTS) << status.error_message();
  start.set_replaces_token("00000000000000000000000000000000");
  EXPECT_EQ(other.OpenDock(start, Once(), &intruder, &first).error_code(),
            grpc::StatusCode::ALREADY_EXISTS);
  // The truck resumes it.
  v1::DockRequest resume;
  resume.mutable_resume()->set_truck_id("t1");
  resume.mutable_resume()->set_token(token);
  std::unique_ptr<client::DockStream> resumed;
  status = truck.OpenDockWith(resume, Once(), &resumed, &first);
  ASSERT_TRUE(status.ok()) << status.error_message();
  resumed->Cancel();
  while (resumed->Read(&response)) {
  }
  resumed->Finish();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  // With the token, the truck may start over instead.
  start.set_replaces_token(token);
  EXPECT_TRUE(truck.OpenDock(start, Once(), &resumed, &first).ok());
  resumed->CloseSend();
  while (resumed->Read(&response)) {
  }
  resumed->Finish();
  EXPECT_EQ(server.Stop(SIGTERM, 15.0), 0);
}

// With gRPC's async API a server hears of a cancel only from the call's
// done event (issue 27's one RPC model): a truck that closes its side ends
// its docking ("stream ended by the truck", counted as cancelled, not
// parked), while one whose stream breaks has its session parked for a
// resume.
TEST(HardeningTest, ClosingItsSideEndsTheDockingButABrokenStreamParksIt) {
  ServerProcess server;
  std::string error;
  ASSERT_TRUE(server.Start({"--dock-resume-grace", "30"}, &error)) << error;
  client::PalletdockClient truck(server.address());
  v1::DockResponse first;
  v1::DockResponse response;
  auto eventually = [&](const std::function<bool()>& condition) {
    for (int i = 0; i < 100 && !condition(); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    return condition();
  };

  std::unique_ptr<client::DockStream> closing;
  ASSERT_TRUE(truck.OpenDock(StartFor("t-close"), Once(), &closing, &first).ok());
  closing->CloseSend();
  while (closing->Read(&response)) {
  }
  EXPECT_TRUE(closing->Finish().ok());
  EXPECT_TRUE(eventually([&] {
    return server.Log().find("stream ended by the truck") != std::string::npos;
  })) << server.Log();
  EXPECT_TRUE(eventually([&] { return Metric(server, "palletdock_trucks_active", {}) == 0.0; }));
  EXPECT_EQ(Metric(server, "palletdock_dockings_total", {"cause=\"cancelled\""}), 1.0);
  EXPECT_EQ(server.Log().find("event=dock_parked truck=t-close"), std::string::npos);

  std::unique_ptr<client::DockStream> breaking;
  ASSERT_TRUE(truck.OpenDock(StartFor("t-break"), Once(), &breaking, &first).ok());
  breaking->Cancel();
  while (breaking->Read(&response)) {
  }
  breaking->Finish();
  EXPECT_TRUE(eventually([&] {
    return server.Log().find("event=dock_parked truck=t-break") != std::string::npos;
  })) << server.Log();
  EXPECT_EQ(Metric(server, "palletdock_trucks_active", {}), 1.0);  // parked, still there
  EXPECT_EQ(Metric(server, "palletdock_dockings_total", {"cause=\"cancelled\""}), 1.0);
  EXPECT_EQ(server.Stop(SIGTERM, 15.0), 0);
}

CameraCalibration Camera(int width, int height) {
  CameraCalibration c;
  c.image_width = width;
  c.image_height = height;
  c.camera_matrix << 0.5 * width, 0.0, 0.5 * width, 0.0, 0.5 * width, 0.5 * height, 0.0, 0.0, 1.0;
  return c;
}

v1::DockRequest ZeroImage(int width, int height, double stamp) {
  std::vector<uchar> png;
  cv::imencode(".png", cv::Mat::zeros(height, width, CV_8UC3), png);
  v1::DockRequest request;
  request.mutable_image()->mutable_image()->set_data(std::string(png.begin(), png.end()));
  request.mutable_image()->set_stamp(stamp);
  return request;
}

TEST(HardeningTest, DockImagesStayWithinTheirMemoryLimits) {
  // 1024 x 1024 images decode to 3 MiB: a 10 MiB budget for all streams
  // holds three, a session keeps at most 4 MiB (one).
  const std::string config =
      WriteConfig("images.json", R"({"limits": {"max_image_memory_bytes": 10485760,
                                    "max_session_image_bytes": 4194304}})");
  ServerProcess server;
  std::string error;
  ASSERT_TRUE(server.Start({"--config", config}, &error)) << error;
  client::PalletdockClient client(server.address());
  // A calibration whose one image exceeds the session's limit: refused at start.
  std::unique_ptr<client::DockStream> stream;
  v1::DockResponse first;
  v1::DockStart start = StartFor("big-camera");
  *start.mutable_calibration() = CalibrationToProto(Camera(2048, 2048));
  grpc::Status status = client.OpenDock(start, Once(), &stream, &first);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(status.error_message().find("limits.max_session_image_bytes"), std::string::npos)
      << status.error_message();
  // Six streams of 1024 x 1024 images: at most three images are held.
  std::vector<std::unique_ptr<client::DockStream>> streams;
  for (int i = 0; i < 6; ++i) {
    v1::DockStart s = StartFor("cam-" + std::to_string(i));
    *s.mutable_calibration() = CalibrationToProto(Camera(1024, 1024));
    streams.emplace_back();
    ASSERT_TRUE(client.OpenDock(s, Once(), &streams.back(), &first).ok());
  }
  for (int round = 0; round < 2; ++round) {
    for (auto& s : streams) EXPECT_TRUE(s->Send(ZeroImage(1024, 1024, round)));
  }
  // An image whose header states another size is refused before decoding.
  EXPECT_TRUE(streams[0]->Send(ZeroImage(640, 480, 3.0)));
  v1::DockResponse response;
  while (streams[0]->Read(&response)) {
  }
  status = streams[0]->Finish();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(status.error_message().rfind("image.image: 640 x 480", 0), 0u)
      << status.error_message();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_GE(Metric(server, "palletdock_images_dropped_total", {"reason=\"memory\""}), 3.0);
  for (size_t i = 1; i < streams.size(); ++i) {
    streams[i]->CloseSend();
    while (streams[i]->Read(&response)) {
    }
    streams[i]->Finish();
  }
  EXPECT_EQ(server.Stop(SIGTERM, 15.0), 0);
}

// A session whose stream broke is parked for a resume without its decoded
// images (stale by then): their bytes leave the budget at once.
TEST(HardeningTest, AParkedSessionHoldsNoImageMemory) {
  ServerProcess server;
  std::string error;
  ASSERT_TRUE(server.Start({}, &error)) << error;
  client::PalletdockClient client(server.address());
  v1::DockStart start = StartFor("parks-with-camera");
  *start.mutable_calibration() = CalibrationToProto(Camera(1024, 1024));
  std::unique_ptr<client::DockStream> stream;
  v1::DockResponse first;
  ASSERT_TRUE(client.OpenDock(start, Once(), &stream, &first).ok());
  for (int k = 0; k < 2; ++k) ASSERT_TRUE(stream->Send(ZeroImage(1024, 1024, 0.1 * k)));
  auto image_bytes = [&] { return Metric(server, "palletdock_dock_image_bytes", {}); };
  auto wait_until = [](const std::function<bool()>& done) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (!done() && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    return done();
  };
  // The live session keeps its images: 1024 x 1024 x 3 bytes each.
  EXPECT_TRUE(wait_until([&] { return image_bytes() >= 1024.0 * 1024 * 3; })) << image_bytes();
  stream->Cancel();  // the stream breaks: the session parks
  EXPECT_TRUE(wait_until([&] { return image_bytes() == 0.0; })) << image_bytes();
  EXPECT_EQ(Metric(server, "palletdock_trucks_active", {}), 1.0);  // still there, parked
  EXPECT_EQ(server.Stop(SIGTERM, 15.0), 0);
  EXPECT_NE(server.Log().find("state=parked"), std::string::npos) << server.Log();
}

}  // namespace
}  // namespace palletdock
