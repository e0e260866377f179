// Faults against palletdockd started as a user starts it: cancelled work,
// killed servers, broken networks, slow and stalled clients, overload.
#include <gtest/gtest.h>
#include <signal.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <future>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "client/lib/palletdock_client.h"
#include "core/geometry/angle.h"
#include "server/adapters/localize_adapter.h"
#include "server/adapters/pose_adapter.h"
#include "tests/server/server_process.h"

namespace palletdock {
namespace {

using testing::HttpGet;
using testing::MetricSum;
using testing::ServerProcess;

// A localization that runs for seconds: 5000 beams of structureless clutter
// searched over a 20 m window, where no candidate is ever accepted and every
// search round runs to its end (about 2 s in-process on this machine).
v1::LocalizeCall LongCall() {
  std::mt19937 random(5);
  std::uniform_real_distribution<double> range(0.5, 10.0);
  LaserScan scan;
  constexpr int kBeams = 5000;
  scan.angle_min = -3.1;
  scan.angle_increment = 6.2 / kBeams;
  scan.range_min = 0.05;
  scan.range_max = 30.0;
  for (int i = 0; i < kBeams; ++i) scan.ranges.push_back(range(random));
  LocalizeRequest request;
  request.scans = {scan};
  request.prior = Pose2d{3.0, 0.0, 0.0};
  request.search = {20.0, kPi};
  v1::LocalizeCall call;
  *call.mutable_request() = RequestToProto(request, "euro");
  return call;
}

double Metric(const ServerProcess& server, const std::string& name,
              const std::vector<std::string>& labels = {}) {
  return MetricSum(HttpGet(server.metrics_port(), "/metrics"), name, labels);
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

}  // namespace
}  // namespace palletdock
