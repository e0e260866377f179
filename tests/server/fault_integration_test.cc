// Faults against palletdockd started as a user starts it: cancelled work,
// unknown resumes, slow and stalled clients, overload (killed servers and
// broken networks: fault_resume_integration_test.cc).
#include <gtest/gtest.h>
#include <signal.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <future>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "client/lib/palletdock_client.h"
#include "core/common/random.h"
#include "core/geometry/angle.h"
#include "core/sim/lidar_simulator.h"
#include "core/sim/scene_generator.h"
#include "proto/convert/localize_adapter.h"
#include "proto/convert/path_adapter.h"
#include "proto/convert/pose_adapter.h"
#include "tests/server/long_call.h"
#include "tests/server/server_process.h"

namespace palletdock {
namespace {

using testing::LongCall;
using testing::MetricsText;
using testing::MetricSum;
using testing::ServerProcess;

double Metric(const ServerProcess& server, const std::string& name,
              const std::vector<std::string>& labels = {}) {
  return MetricSum(MetricsText(server.metrics_port()), name, labels);
}

TEST(FaultTest, CancellingARunningLocalizationFreesTheWorker) {
  ServerProcess server;
  std::string error;
  ASSERT_TRUE(server.Start({"--workers", "1"}, &error)) << error;
  client::PalletdockClient client(server.address());
  ASSERT_TRUE(client.WaitForConnected(5.0));
  auto stub = v1::Palletdock::NewStub(
      grpc::CreateChannel(server.address(), grpc::InsecureChannelCredentials()));
  for (int round = 0; round < 2; ++round) {
    // The one worker takes the long call at once (the queue is empty); it is
    // cancelled a small fraction of its run time later.
    grpc::ClientContext context;
    v1::LocalizeReply reply;
    std::thread canceller([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(150));
      context.TryCancel();
    });
    const grpc::Status status = stub->Localize(&context, LongCall(), &reply);
    canceller.join();
    EXPECT_EQ(status.error_code(), grpc::StatusCode::CANCELLED);
    // The next request is served by the same, single worker...
    v1::LocalizeCall quick = LongCall();
    quick.mutable_request()->mutable_search()->set_radius(0.2);
    quick.mutable_request()->mutable_scans(0)->mutable_ranges()->Truncate(500);
    v1::LocalizeReply quick_reply;
    EXPECT_TRUE(client.Localize(quick, &quick_reply, 60.0).ok());
  }
  // ...and the long searches were stopped part-way, not run to their end
  // and discarded: each ended as a cancelled localization.
  EXPECT_EQ(Metric(server, "palletdock_localizations_total", {"outcome=\"cancelled\""}), 2.0);
  EXPECT_EQ(Metric(server, "palletdock_localizations_total", {"outcome=\"rejected\""}), 2.0);
  EXPECT_EQ(server.Stop(SIGTERM, 15.0), 0);
}

TEST(FaultTest, ResumeOfAnUnknownSessionIsRefusedWithNotFound) {
  ServerProcess server;
  std::string error;
  ASSERT_TRUE(server.Start({}, &error)) << error;
  client::PalletdockClient client(server.address());
  v1::DockRequest resume;
  resume.mutable_resume()->set_truck_id("nobody");
  resume.mutable_resume()->set_token("0123456789abcdef0123456789abcdef");
  std::unique_ptr<client::DockStream> stream;
  v1::DockResponse first;
  client::BackoffOptions once;
  once.max_attempts = 1;
  const grpc::Status status = client.OpenDockWith(resume, once, &stream, &first);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::NOT_FOUND) << status.error_message();
  EXPECT_EQ(status.error_message().rfind("resume.token", 0), 0u) << status.error_message();
  resume.mutable_resume()->clear_token();
  EXPECT_EQ(client.OpenDockWith(resume, once, &stream, &first).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(server.Stop(SIGTERM, 15.0), 0);
}

long RssKilobytes(pid_t pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmRSS:", 0) == 0) return std::atol(line.c_str() + 6);
  }
  return -1;
}

v1::DockStart StartFor(const std::string& truck) {
  v1::DockStart start;
  start.set_truck_id(truck);
  *start.mutable_pallet_prior() = PoseToProto({3.0, 0.4, 0.1});
  return start;
}

TEST(FaultTest, StalledAndNonReadingClientsAreCutOffByTheIdleTimeout) {
  ServerProcess server;
  std::string error;
  // No per-truck message rate limit: the flood must meet flow control, not
  // the limiter.
  ASSERT_TRUE(server.Start(
      {"--workers", "1", "--dock-idle-timeout", "1", "--rate-limit-stream-messages", "0"}, &error))
      << error;
  client::PalletdockClient client(server.address());
  ASSERT_TRUE(client.WaitForConnected(5.0));
  const long rss_before = RssKilobytes(server.pid());
  auto stub = v1::Palletdock::NewStub(
      grpc::CreateChannel(server.address(), grpc::InsecureChannelCredentials()));

  // A start and then nothing.
  grpc::ClientContext stalled_context;
  auto stalled = stub->Dock(&stalled_context);
  v1::DockRequest request;
  *request.mutable_start() = StartFor("stalled");
  ASSERT_TRUE(stalled->Write(request));
  // Odometry as fast as it goes, never reading an answer.
  grpc::ClientContext deaf_context;
  auto deaf = stub->Dock(&deaf_context);
  *request.mutable_start() = StartFor("deaf");
  ASSERT_TRUE(deaf->Write(request));
  auto flood = std::async(std::launch::async, [&] {
    v1::DockRequest odometry;
    odometry.mutable_odometry()->set_stamp(0.0);
    *odometry.mutable_odometry()->mutable_posture() = PostureToProto({});
    long written = 0;
    while (deaf->Write(odometry)) {
      odometry.mutable_odometry()->set_sequence(++written);
      odometry.mutable_odometry()->set_stamp(0.02 * written);
    }
    return written;
  });

  // A stream that never says anything at all.
  grpc::ClientContext mute_context;
  auto mute = stub->Dock(&mute_context);

  // Meanwhile other clients are served.
  v1::LocalizeCall quick = LongCall();
  quick.mutable_request()->mutable_search()->set_radius(0.2);
  quick.mutable_request()->mutable_scans(0)->mutable_ranges()->Truncate(300);
  for (int i = 0; i < 3; ++i) {
    v1::LocalizeReply reply;
    EXPECT_TRUE(client.Localize(quick, &reply, 30.0).ok());
  }
  // Both streams end without the test doing anything more.
  v1::DockResponse response;
  while (stalled->Read(&response)) {
  }
  EXPECT_FALSE(stalled->Finish().ok());
  while (mute->Read(&response)) {
  }
  EXPECT_FALSE(mute->Finish().ok());
  ASSERT_EQ(flood.wait_for(std::chrono::seconds(60)), std::future_status::ready);
  const long written = flood.get();
  while (deaf->Read(&response)) {
  }
  EXPECT_FALSE(deaf->Finish().ok());
  EXPECT_GT(written, 0);

  // Their sessions were aborted, said why, and were freed: the trucks may
  // start again, and nothing is held.
  for (const char* truck : {"stalled", "deaf"}) {
    // The client may see its stream end a moment before the server logs it.
    const std::string line =
        std::string("event=dock_state truck=") + truck + " state=aborted cause=idle_timeout";
    for (int i = 0; i < 200 && server.Log().find(line) == std::string::npos; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    EXPECT_NE(server.Log().find(line), std::string::npos) << truck << "\n" << server.Log();
    std::unique_ptr<client::DockStream> again;
    v1::DockResponse first;
    client::BackoffOptions once;
    once.max_attempts = 1;
    EXPECT_TRUE(client.OpenDock(StartFor(truck), once, &again, &first).ok()) << truck;
    again->CloseSend();
    again->Finish();
  }
  EXPECT_EQ(Metric(server, "palletdock_dockings_total", {"cause=\"idle\""}), 2.0);
  EXPECT_EQ(Metric(server, "palletdock_dock_streams_active"), 0.0);
  EXPECT_EQ(Metric(server, "palletdock_trucks_active"), 0.0);
  // The flood's messages were not buffered without bound: the server's
  // writes blocked on flow control and the stream was cut.
  const long rss_after = RssKilobytes(server.pid());
  EXPECT_LT(rss_after - rss_before, 100 * 1024) << rss_before << " kB -> " << rss_after << " kB";
  EXPECT_EQ(server.Stop(SIGTERM, 15.0), 0);
}

TEST(FaultTest, BurstOfTenTimesTheSustainableLoadIsRejectedFastAndTheServerRecovers) {
  ServerProcess server;
  std::string error;
  // Sustainable: one running and two waiting. The burst is ten times that.
  ASSERT_TRUE(server.Start({"--workers", "1", "--queue-capacity", "2"}, &error)) << error;
  client::PalletdockClient client(server.address());
  ASSERT_TRUE(client.WaitForConnected(5.0));
  v1::LocalizeCall call = LongCall();
  call.mutable_request()->mutable_scans(0)->mutable_ranges()->Truncate(2000);
  constexpr int kBurst = 30;
  struct Outcome {
    grpc::Status status;
    std::chrono::steady_clock::time_point ended;
  };
  std::vector<std::future<Outcome>> calls;
  for (int i = 0; i < kBurst; ++i) {
    calls.push_back(std::async(std::launch::async, [&] {
      v1::LocalizeReply reply;
      grpc::Status status = client.Localize(call, &reply, 120.0);
      return Outcome{status, std::chrono::steady_clock::now()};
    }));
  }
  int served = 0, rejected = 0, other = 0;
  auto first_served = std::chrono::steady_clock::time_point::max();
  auto last_rejected = std::chrono::steady_clock::time_point::min();
  for (auto& c : calls) {
    ASSERT_EQ(c.wait_for(std::chrono::seconds(120)), std::future_status::ready);
    const Outcome o = c.get();
    if (o.status.ok()) {
      ++served;
      first_served = std::min(first_served, o.ended);
    } else if (o.status.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED) {
      ++rejected;
      last_rejected = std::max(last_rejected, o.ended);
    } else {
      ++other;
    }
  }
  // Every call ended, most were refused, and those that were had their
  // answer before the first accepted call had its localization.
  EXPECT_EQ(served + rejected, kBurst);
  EXPECT_EQ(other, 0);
  EXPECT_GE(served, 3);
  EXPECT_GT(rejected, kBurst / 2);
  EXPECT_LT(last_rejected, first_served);
  EXPECT_EQ(Metric(server, "palletdock_work_rejected_total"), static_cast<double>(rejected));
  // Right after, the server serves normally: a clean scene is found.
  const GeneratedScene scene = *GenerateScene(SceneKind::kClean, 3);
  LocalizeRequest clean;
  clean.scans = *SimulateScans(scene.scene, SickS3000(), 5, Rng::Derive(3, 1));
  clean.prior = scene.prior;
  clean.search = scene.search;
  v1::LocalizeCall normal;
  *normal.mutable_request() = RequestToProto(clean, "euro");
  v1::LocalizeReply reply;
  ASSERT_TRUE(client.Localize(normal, &reply, 30.0).ok());
  EXPECT_TRUE(reply.result().accepted());
  EXPECT_NEAR(reply.result().pose().x(), scene.target->x, 0.02);
  EXPECT_EQ(server.Stop(SIGTERM, 15.0), 0);
}

}  // namespace
}  // namespace palletdock
