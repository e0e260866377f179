// Docking accuracy over live Dock streams: many simulated trucks at once
// against palletdockd on loopback, with and without an emulated network
// (latency, jitter, lost messages), each final pose checked against the
// truth of its simulated pallet.
#include <gtest/gtest.h>
#include <signal.h>

#include <cmath>
#include <cstdio>
#include <future>
#include <string>
#include <vector>

#include "client/lib/palletdock_client.h"
#include "client/palletctl/simulated_truck.h"
#include "core/common/random.h"
#include "core/geometry/angle.h"
#include "tests/server/server_process.h"

namespace palletdock {
namespace {

using testing::ServerProcess;

// The bounds on the final pose against the docking goal.
constexpr double kMaxLongitudinal = 0.010;  // m
constexpr double kMaxLateral = 0.005;       // m
const double kMaxHeading = DegToRad(0.3);

// Trucks docking at once, each paced to the wall clock as a real truck is.
// An accelerated truck clock would not make the test shorter: what bounds
// it is the server's CPU for the re-localizations (about 50 fits of 10 ms
// per docking), and a server short of it refuses fits, which is a test of
// overload rather than of accuracy. Five at a time leave room for the rest
// of the suite running beside it (ten at once on an idle 2-core machine
// dock as well: the figures of the note); a batch takes about 10 s.
constexpr int kParallel = 5;

class DockAccuracyTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    server_ = new ServerProcess();
    std::string error;
    // The server's defaults (rate limits included) on loopback.
    if (!server_->Start({}, &error)) {
      ADD_FAILURE() << error;
      delete server_;
      server_ = nullptr;
    }
  }
  static void TearDownTestSuite() {
    if (server_ != nullptr) server_->Stop(SIGTERM, 10.0);
    delete server_;
    server_ = nullptr;
  }
  void SetUp() override {
    if (server_ == nullptr) GTEST_SKIP() << "palletdockd did not start";
  }

  // A truck of seed `seed`: its pallet 2.6 to 3.8 m ahead, up to 0.36 m
  // aside and 0.2 rad turned (drawn from the seed).
  static palletctl::SimulatedTruckOptions Truck(std::uint64_t seed,
                                                const palletctl::NetworkEmulationOptions& net) {
    palletctl::SimulatedTruckOptions o;
    Rng rng(Rng::Derive(seed, 99));
    o.truck_id = "accuracy-" + std::to_string(seed);
    o.seed = seed;
    o.pallet = {rng.Uniform(2.6, 3.8), rng.Uniform(-0.36, 0.36), rng.Uniform(-0.2, 0.2)};
    o.realtime = true;
    o.network = net;
    o.reconnect = false;
    return o;
  }

  // Docks the trucks of `seeds`, kParallel at a time; the number within
  // the bounds (each one printed).
  static int DockWithin(const std::vector<std::uint64_t>& seeds,
                        const palletctl::NetworkEmulationOptions& net, int* docked) {
    client::PalletdockClient client(server_->address());
    int within = 0;
    *docked = 0;
    for (size_t first = 0; first < seeds.size(); first += kParallel) {
      std::vector<
          std::pair<palletctl::SimulatedTruckOptions, std::future<palletctl::SimulatedTruckResult>>>
          runs;
      for (size_t i = first; i < std::min(seeds.size(), first + kParallel); ++i) {
        palletctl::SimulatedTruckOptions o = Truck(seeds[i], net);
        runs.emplace_back(o, std::async(std::launch::async, [&client, o] {
                            return palletctl::RunSimulatedTruck(client, o);
                          }));
      }
      for (auto& [o, future] : runs) {
        const palletctl::SimulatedTruckResult r = future.get();
        const bool ok = r.status.ok() && r.docked();
        const bool in = ok && std::abs(r.longitudinal_error) <= kMaxLongitudinal &&
                        std::abs(r.lateral_error) <= kMaxLateral &&
                        std::abs(r.heading_error) <= kMaxHeading;
        *docked += ok ? 1 : 0;
        within += in ? 1 : 0;
        std::printf(
            "seed %2llu pallet (%.2f, %+.2f, %+.2f): %s, longitudinal %+6.1f mm, lateral %+5.1f "
            "mm, heading %+.2f deg, %d re-localizations applied, %ld lost%s\n",
            static_cast<unsigned long long>(o.seed), o.pallet.x, o.pallet.y, o.pallet.theta,
            r.status.ok() ? r.final_state_name().c_str() : r.status.error_message().c_str(),
            1e3 * r.longitudinal_error, 1e3 * r.lateral_error, RadToDeg(r.heading_error),
            r.relocalizations_applied, r.network_lost, in ? "" : "  (outside the bounds)");
      }
    }
    return within;
  }

  static ServerProcess* server_;
};

ServerProcess* DockAccuracyTest::server_ = nullptr;

std::vector<std::uint64_t> Seeds(std::uint64_t first, int count) {
  std::vector<std::uint64_t> seeds;
  for (int i = 0; i < count; ++i) seeds.push_back(first + i);
  return seeds;
}

// 20 dockings over a direct loopback link: at least 90 % within the bounds.
TEST_F(DockAccuracyTest, NineInTenDockWithinTheBoundsOverTheStream) {
  int docked = 0;
  const int within = DockWithin(Seeds(21, 20), {}, &docked);
  EXPECT_EQ(docked, 20);
  EXPECT_GE(within, 18);
}

// 20 dockings with 20 +- 10 ms each way (commands are applied 20 to 60 ms
// after the odometry they answer, scans reach the server late): the same.
TEST_F(DockAccuracyTest, NineInTenDockWithinTheBoundsWithNetworkLatency) {
  palletctl::NetworkEmulationOptions net;
  net.latency = 0.020;
  net.jitter = 0.010;
  int docked = 0;
  const int within = DockWithin(Seeds(41, 20), net, &docked);
  EXPECT_EQ(docked, 20);
  EXPECT_GE(within, 18);
}

// Lost scans, odometry updates and commands (5 %) on top: every truck
// still docks (a lost command leaves the previous one in force).
TEST_F(DockAccuracyTest, TrucksDockThroughLostMessages) {
  palletctl::NetworkEmulationOptions net;
  net.latency = 0.020;
  net.jitter = 0.010;
  net.loss = 0.05;
  int docked = 0;
  const int within = DockWithin(Seeds(61, 10), net, &docked);
  EXPECT_EQ(docked, 10);
  EXPECT_GE(within, 8);
}

}  // namespace
}  // namespace palletdock
