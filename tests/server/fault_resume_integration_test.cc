// Dock streams through faults of the link: palletdockd killed and restarted
// on its port mid-docking, and the network cut under a live stream. The
// server is started as a user starts it; the truck is the simulated one.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <future>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "client/lib/palletdock_client.h"
#include "client/palletctl/simulated_truck.h"
#include "tests/server/server_process.h"

namespace palletdock {
namespace {

using testing::ServerProcess;

// A TCP relay between the client and the server, whose connections the test
// can cut: a network break that neither side causes.
class CuttableRelay {
 public:
  explicit CuttableRelay(int target_port) : target_port_(target_port) {
    listener_ = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = 0;
    inet_pton(AF_INET, "127.0.0.1", &address.sin_addr);
    bind(listener_, reinterpret_cast<sockaddr*>(&address), sizeof(address));
    listen(listener_, 16);
    socklen_t length = sizeof(address);
    getsockname(listener_, reinterpret_cast<sockaddr*>(&address), &length);
    port_ = ntohs(address.sin_port);
    acceptor_ = std::thread([this] { Accept(); });
  }
  ~CuttableRelay() {
    stopping_ = true;
    shutdown(listener_, SHUT_RDWR);
    close(listener_);
    acceptor_.join();
    Cut();
    for (std::thread& t : pumps_) t.join();
  }
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  // Breaks every connection relayed so far; new ones are relayed again.
  void Cut() {
    std::lock_guard<std::mutex> lock(mutex_);
    for (int fd : sockets_) shutdown(fd, SHUT_RDWR);
    ++cuts_;
  }

 private:
  void Accept() {
    while (!stopping_) {
      const int client = accept(listener_, nullptr, nullptr);
      if (client < 0) continue;
      const int server = socket(AF_INET, SOCK_STREAM, 0);
      sockaddr_in address{};
      address.sin_family = AF_INET;
      address.sin_port = htons(static_cast<uint16_t>(target_port_));
      inet_pton(AF_INET, "127.0.0.1", &address.sin_addr);
      if (connect(server, reinterpret_cast<sockaddr*>(&address), sizeof(address)) != 0) {
        close(client);
        close(server);
        continue;
      }
      std::lock_guard<std::mutex> lock(mutex_);
      sockets_.push_back(client);
      sockets_.push_back(server);
      pumps_.emplace_back([client, server] { Pump(client, server); });
    }
  }
  static void Pump(int a, int b) {
    pollfd fds[2] = {{a, POLLIN, 0}, {b, POLLIN, 0}};
    char buffer[16384];
    for (;;) {
      if (poll(fds, 2, 200) < 0) break;
      bool open = true;
      for (int k = 0; k < 2 && open; ++k) {
        if (fds[k].revents == 0) continue;
        const ssize_t n = read(fds[k].fd, buffer, sizeof(buffer));
        open = n > 0 && write(fds[1 - k].fd, buffer, n) == n;
      }
      if (!open) break;
    }
    shutdown(a, SHUT_RDWR);
    shutdown(b, SHUT_RDWR);
  }

  const int target_port_;
  int listener_ = -1;
  int port_ = 0;
  std::atomic<bool> stopping_{false};
  std::thread acceptor_;
  std::mutex mutex_;
  std::vector<int> sockets_;
  std::vector<std::thread> pumps_;
  int cuts_ = 0;
};

int PortOf(const std::string& address) {
  return std::atoi(address.c_str() + address.rfind(':') + 1);
}

// Every command the truck drove by belongs to a path announced on the same
// stream, and after a restart no path of an earlier stream is driven.
void ExpectNoStalePath(const palletctl::SimulatedTruckResult& r) {
  std::set<std::uint64_t> earlier;
  for (size_t i = 0; i < r.streams.size(); ++i) {
    const auto& stream = r.streams[i];
    const std::set<std::uint64_t> announced(stream.paths.begin(), stream.paths.end());
    for (std::uint64_t driven : stream.driven_paths) {
      EXPECT_NE(driven, 0u) << "stream " << i << " drove with no path";
      EXPECT_TRUE(announced.count(driven))
          << "stream " << i << " drove path " << driven << " not announced on it";
      if (stream.restarted) {
        EXPECT_FALSE(earlier.count(driven)) << "stream " << i << " drove a stale path";
      }
    }
    earlier.insert(announced.begin(), announced.end());
  }
}

// A truck docking in real time on its own thread, and when its first path
// arrived.
struct RunningTruck {
  std::atomic<bool> following{false};
  std::atomic<int> initial_localizations{0};  // first fits a path was planned on
  std::future<palletctl::SimulatedTruckResult> result;

  void Start(client::PalletdockClient* client, palletctl::SimulatedTruckOptions options) {
    options.realtime = true;
    options.observer = [this](const v1::DockResponse& r) {
      if (r.has_path()) following = true;
      if (r.has_localization() && r.localization().initial() && r.localization().applied())
        ++initial_localizations;
    };
    result = std::async(std::launch::async, [client, options] {
      return palletctl::RunSimulatedTruck(*client, options);
    });
  }
  bool WaitFollowing(double seconds) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (!following && std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    return following;
  }
};

TEST(LinkFaultTest, ServerKilledMidStreamAndRestartedTheTruckDocksAfterRelocalizing) {
  ServerProcess server;
  std::string error;
  ASSERT_TRUE(server.Start({}, &error)) << error;
  const std::string address = server.address();
  client::PalletdockClient client(address);
  ASSERT_TRUE(client.WaitForConnected(5.0));
  palletctl::SimulatedTruckOptions options;
  options.truck_id = "killed";
  options.seed = 31;
  RunningTruck truck;
  truck.Start(&client, options);
  ASSERT_TRUE(truck.WaitFollowing(30.0));
  std::this_thread::sleep_for(std::chrono::milliseconds(400));  // on the way
  EXPECT_EQ(server.Stop(SIGKILL, 5.0), 128 + SIGKILL);
  // The same port, as a supervisor restarts it.
  ASSERT_TRUE(server.Start({"--listen", address}, &error)) << error;
  ASSERT_EQ(server.address(), address);

  const palletctl::SimulatedTruckResult r = truck.result.get();
  ASSERT_TRUE(r.status.ok()) << client::DescribeStatus(r.status);
  EXPECT_TRUE(r.docked()) << r.final_state_name() << ": " << r.reason;
  // The new server did not know the session: the truck started over,
  // standing, from a new localization, and drove only the new path.
  EXPECT_GE(r.link_breaks, 1);
  EXPECT_EQ(r.restarts, 1);
  EXPECT_EQ(r.resumes, 0);
  EXPECT_EQ(truck.initial_localizations.load(), 2);
  ASSERT_EQ(r.streams.size(), 2u);
  EXPECT_TRUE(r.streams[1].restarted);
  ASSERT_FALSE(r.streams[1].paths.empty());
  ExpectNoStalePath(r);
  // At the pallet's docking goal by the simulator's truth, with margin for
  // the fixes arriving later in truck time on a loaded machine (accuracy
  // itself is the docking tests' subject).
  EXPECT_LT(std::abs(r.lateral_error), 0.04);
  EXPECT_LT(std::abs(r.longitudinal_error), 0.06);
  EXPECT_NE(server.Log().find("event=dock_start truck=killed"), std::string::npos);
  EXPECT_EQ(server.Stop(SIGTERM, 15.0), 0);
}

TEST(LinkFaultTest, NetworkBreakResumesTheSameSessionAndPath) {
  ServerProcess server;
  std::string error;
  ASSERT_TRUE(server.Start({}, &error)) << error;
  CuttableRelay relay(PortOf(server.address()));
  client::PalletdockClient client(relay.address());
  ASSERT_TRUE(client.WaitForConnected(5.0));
  palletctl::SimulatedTruckOptions options;
  options.truck_id = "cut";
  options.seed = 32;
  RunningTruck truck;
  truck.Start(&client, options);
  ASSERT_TRUE(truck.WaitFollowing(30.0));
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  relay.Cut();

  const palletctl::SimulatedTruckResult r = truck.result.get();
  ASSERT_TRUE(r.status.ok()) << client::DescribeStatus(r.status);
  EXPECT_TRUE(r.docked()) << r.final_state_name() << ": " << r.reason;
  EXPECT_EQ(r.link_breaks, 1);
  EXPECT_EQ(r.resumes, 1);
  EXPECT_EQ(r.restarts, 0);
  // The session went on: no second first localization, the same path.
  EXPECT_EQ(truck.initial_localizations.load(), 1);
  ASSERT_EQ(r.streams.size(), 2u);
  ASSERT_EQ(r.streams[0].paths.size(), 1u);
  EXPECT_EQ(r.streams[1].paths, r.streams[0].paths);
  EXPECT_FALSE(r.streams[1].driven_paths.empty());
  ExpectNoStalePath(r);
  // At the pallet's docking goal by the simulator's truth, with margin for
  // the fixes arriving later in truck time on a loaded machine (accuracy
  // itself is the docking tests' subject).
  EXPECT_LT(std::abs(r.lateral_error), 0.04);
  EXPECT_LT(std::abs(r.longitudinal_error), 0.06);
  const std::string log = server.Log();
  EXPECT_NE(log.find("event=dock_parked truck=cut"), std::string::npos) << log;
  EXPECT_NE(log.find("event=dock_resume truck=cut"), std::string::npos) << log;
  EXPECT_EQ(server.Stop(SIGTERM, 15.0), 0);
}

}  // namespace
}  // namespace palletdock
