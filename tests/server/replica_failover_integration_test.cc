// Issue 26, "a fleet that survives losing a server": three palletdockd
// replicas behind a real haproxy (Debian's, started here with
// deploy/haproxy/haproxy.cfg as deploy/ ships it: HTTP/2 to each replica,
// the gRPC health check, trucks pinned by id), simulated trucks docking in
// real time through it, and one replica lost mid-docking: killed with
// SIGKILL, or drained with SIGTERM as a rolling update does. Every truck must
// dock within the docking bars (docs/accuracy.md), the lost replica's trucks
// by starting over on another one from where they stand, with none lost or
// stuck.
//
// The truck count is PALLETDOCK_FAILOVER_TRUCKS (default 30), so that the
// same test runs larger by hand.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "client/lib/palletdock_client.h"
#include "client/palletctl/simulated_truck.h"
#include "core/common/random.h"
#include "core/geometry/angle.h"
#include "tests/server/server_process.h"

namespace palletdock {
namespace {

using testing::ServerProcess;
using Clock = std::chrono::steady_clock;

// The docking bars of docs/accuracy.md.
constexpr double kMaxLongitudinal = 0.010;  // m
constexpr double kMaxLateral = 0.005;       // m
const double kMaxHeading = DegToRad(0.3);

double Seconds(Clock::time_point from, Clock::time_point to) {
  return std::chrono::duration<double>(to - from).count();
}

// A loopback port nobody listens on now (haproxy needs one in its config).
int FreePort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t length = sizeof(address);
  if (bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) != 0 ||
      getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) != 0) {
    close(fd);
    return 0;
  }
  close(fd);
  return ntohs(address.sin_port);
}

// haproxy in the foreground (-db) on deploy/haproxy/haproxy.cfg, the
// replicas' addresses and the probe given by the environment the config
// reads.
class HaproxyProcess {
 public:
  ~HaproxyProcess() { Stop(); }

  bool Start(const std::vector<std::string>& replicas, std::string* error) {
    port_ = FreePort();
    char dir_template[] = "/tmp/palletdock_haproxy_XXXXXX";
    if (port_ == 0 || mkdtemp(dir_template) == nullptr) {
      *error = "no free port or temporary folder";
      return false;
    }
    dir_ = dir_template;
    stats_ = dir_ + "/stats.sock";
    log_ = dir_ + "/haproxy.log";
    pid_ = fork();
    if (pid_ == 0) {
      setenv("PALLETDOCK_LB_BIND", ("127.0.0.1:" + std::to_string(port_)).c_str(), 1);
      setenv("PALLETDOCK_LB_STATS", stats_.c_str(), 1);
      setenv("PALLETDOCK_HEALTH_CHECK", PALLETDOCK_SOURCE_DIR "/deploy/haproxy/health-check.sh", 1);
      setenv("PALLETDOCK_PROBE_PATH", HEALTH_PROBE_DIR ":/usr/bin:/bin", 1);
      for (size_t i = 0; i < replicas.size(); ++i)
        setenv(("PALLETDOCK_REPLICA_" + std::to_string(i + 1)).c_str(), replicas[i].c_str(), 1);
      const int fd = open(log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
      dup2(fd, STDOUT_FILENO);
      dup2(fd, STDERR_FILENO);
      execlp("haproxy", "haproxy", "-db", "-f", PALLETDOCK_SOURCE_DIR "/deploy/haproxy/haproxy.cfg",
             static_cast<char*>(nullptr));
      _exit(127);
    }
    // Up when every replica passed its health checks (rise 2, inter 1 s).
    for (int k = 0; k < 100; ++k) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        *error = "haproxy exited: " + Log();
        return false;
      }
      if (CountUp() == static_cast<int>(replicas.size())) return true;
    }
    *error = "the replicas did not come up in haproxy within 10 s: " + Stat() + Log();
    return false;
  }

  void Stop() {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      int status = 0;
      for (int k = 0; k < 50 && waitpid(pid_, &status, WNOHANG) != pid_; ++k)
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      kill(pid_, SIGKILL);
      waitpid(pid_, &status, WNOHANG);
      pid_ = -1;
    }
    if (!dir_.empty()) {
      std::remove(stats_.c_str());
      std::remove(log_.c_str());
      rmdir(dir_.c_str());
      dir_.clear();
    }
  }

  // The admin socket's `show stat` (CSV).
  std::string Stat() const {
    const int fd = socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::snprintf(address.sun_path, sizeof(address.sun_path), "%s", stats_.c_str());
    std::string out;
    if (connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) == 0) {
      const char command[] = "show stat\n";
      if (write(fd, command, sizeof(command) - 1) == sizeof(command) - 1) {
        char buffer[4096];
        for (ssize_t n; (n = read(fd, buffer, sizeof(buffer))) > 0;) out.append(buffer, n);
      }
    }
    close(fd);
    return out;
  }

  // Backend servers whose status is UP.
  int CountUp() const {
    std::istringstream csv(Stat());
    int up = 0;
    for (std::string line; std::getline(csv, line);) {
      if (line.rfind("palletdock_replicas,replica", 0) != 0) continue;
      std::vector<std::string> fields;
      std::stringstream row(line);
      for (std::string field; std::getline(row, field, ',');) fields.push_back(field);
      if (fields.size() > 17 && fields[17] == "UP") ++up;
    }
    return up;
  }

  std::string Log() const {
    std::ifstream in(log_);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }

 private:
  pid_t pid_ = -1;
  int port_ = 0;
  std::string dir_, stats_, log_;
};

int TruckCount() {
  const char* env = std::getenv("PALLETDOCK_FAILOVER_TRUCKS");
  const int n = env != nullptr ? std::atoi(env) : 30;
  return std::clamp(n, 1, 200);
}

// What one truck saw, in wall time.
struct TruckLog {
  std::mutex mutex;
  bool following = false;
  std::vector<Clock::time_point> paths;  // each path announcement
};

// Three replicas behind haproxy, the trucks docking through it, and the
// replica holding the most dockings sent `signal` once every truck drives:
// SIGKILL (it dies) or SIGTERM (it drains, `drain_seconds` short enough
// that some of its streams are still running when the drain ends).
void RunFleetThroughALostReplica(int signal) {
  if (std::system("command -v haproxy > /dev/null 2>&1") != 0)
    FAIL() << "haproxy is not installed (deploy/install-deps.sh installs it)";
  constexpr int kReplicas = 3;
  constexpr double kDrainSeconds = 2.0;
  std::vector<std::unique_ptr<ServerProcess>> replicas;
  std::vector<std::string> addresses;
  for (int i = 0; i < kReplicas; ++i) {
    replicas.push_back(std::make_unique<ServerProcess>());
    std::string error;
    // Each replica on one worker: three share this machine's cores.
    ASSERT_TRUE(replicas.back()->Start(
        {"--workers", "1", "--drain-seconds", std::to_string(kDrainSeconds)}, &error))
        << error;
    addresses.push_back(replicas.back()->address());
  }
  HaproxyProcess haproxy;
  {
    std::string error;
    ASSERT_TRUE(haproxy.Start(addresses, &error)) << error;
  }

  const int trucks = TruckCount();
  std::vector<std::unique_ptr<TruckLog>> logs;
  std::vector<palletctl::SimulatedTruckOptions> options;
  for (int i = 0; i < trucks; ++i) {
    logs.push_back(std::make_unique<TruckLog>());
    palletctl::SimulatedTruckOptions o;
    const std::uint64_t seed = 300 + i;
    Rng rng(Rng::Derive(seed, 99));
    o.truck_id = "failover-" + std::to_string(i);
    o.seed = seed;
    // Pallets 2.6 to 3.8 m ahead, up to 0.36 m aside and 0.2 rad turned:
    // every path curves.
    o.pallet = {rng.Uniform(2.6, 3.8), rng.Uniform(-0.36, 0.36), rng.Uniform(-0.2, 0.2)};
    o.realtime = true;
    o.footprint_rays = 2;
    o.max_time = 90.0;
    TruckLog* log = logs.back().get();
    o.observer = [log](const v1::DockResponse& r) {
      std::lock_guard<std::mutex> lock(log->mutex);
      if (r.has_path()) log->paths.push_back(Clock::now());
      if (r.has_state() && r.state().state() == v1::DOCK_STATE_FOLLOWING) log->following = true;
    };
    options.push_back(o);
  }

  // Each truck on a connection of its own, as separate trucks are.
  std::vector<std::unique_ptr<client::PalletdockClient>> clients;
  for (int i = 0; i < trucks; ++i)
    clients.push_back(std::make_unique<client::PalletdockClient>(
        haproxy.address(), client::TlsOptions{}, client::Connection::kOwn));
  const Clock::time_point start = Clock::now();
  std::vector<std::future<palletctl::SimulatedTruckResult>> runs;
  for (int i = 0; i < trucks; ++i) {
    runs.push_back(std::async(std::launch::async, [&clients, &options, i] {
      return palletctl::RunSimulatedTruck(*clients[i], options[i]);
    }));
    // Trucks arrive a few at a time, as a fleet does.
    std::this_thread::sleep_for(std::chrono::milliseconds(40));
  }

  // Kill the replica holding the most dockings once every truck drives.
  for (int k = 0; k < 200; ++k) {
    int following = 0;
    for (auto& log : logs) {
      std::lock_guard<std::mutex> lock(log->mutex);
      following += log->following ? 1 : 0;
    }
    if (following == trucks) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  int victim = 0;
  double most = -1.0;
  std::vector<double> active(kReplicas, 0.0);
  for (int i = 0; i < kReplicas; ++i) {
    active[i] = testing::MetricSum(testing::MetricsText(replicas[i]->metrics_port()),
                                   "palletdock_trucks_active", {});
    if (active[i] > most) {
      most = active[i];
      victim = i;
    }
  }
  const Clock::time_point killed_at = Clock::now();
  replicas[victim]->Signal(signal);
  std::printf("%s replica %d (%.0f of the trucks on %.0f / %.0f / %.0f) %.1f s after the start\n",
              signal == SIGKILL ? "killed" : "drained", victim + 1, most, active[0], active[1],
              active[2], Seconds(start, killed_at));
  // A draining replica finishes its drain and exits cleanly.
  if (signal == SIGTERM) {
    EXPECT_EQ(replicas[victim]->Wait(kDrainSeconds + 10.0), 0);
  }
  EXPECT_GT(most, 0.0);

  int docked = 0, within = 0, lost = 0, stuck = 0, restarted = 0, resumed = 0;
  double worst_longitudinal = 0.0, worst_lateral = 0.0, worst_heading = 0.0;
  double worst_recovery = 0.0, last_end = 0.0;
  for (int i = 0; i < trucks; ++i) {
    // Every truck's max_time is 90 s of truck time; a future not ready
    // 30 s later is a truck stuck.
    if (runs[i].wait_until(start + std::chrono::seconds(120)) != std::future_status::ready) {
      ++stuck;
      std::printf("truck %d: stuck\n", i);
      continue;
    }
    const palletctl::SimulatedTruckResult r = runs[i].get();
    const bool ok = r.status.ok() && r.docked();
    const bool in = ok && std::abs(r.longitudinal_error) <= kMaxLongitudinal &&
                    std::abs(r.lateral_error) <= kMaxLateral &&
                    std::abs(r.heading_error) <= kMaxHeading;
    docked += ok ? 1 : 0;
    within += in ? 1 : 0;
    lost += ok ? 0 : 1;
    restarted += r.restarts > 0 ? 1 : 0;
    resumed += r.resumes > 0 ? 1 : 0;
    if (ok) {
      worst_longitudinal = std::max(worst_longitudinal, std::abs(r.longitudinal_error));
      worst_lateral = std::max(worst_lateral, std::abs(r.lateral_error));
      worst_heading = std::max(worst_heading, std::abs(r.heading_error));
    }
    // Recovery: from the kill to the first path of the new docking.
    double recovery = 0.0;
    if (r.link_breaks > 0) {
      std::lock_guard<std::mutex> lock(logs[i]->mutex);
      for (Clock::time_point t : logs[i]->paths) {
        if (t > killed_at) {
          recovery = Seconds(killed_at, t);
          break;
        }
      }
      worst_recovery = std::max(worst_recovery, recovery);
    }
    last_end = std::max(last_end, Seconds(start, Clock::now()));
    std::printf(
        "truck %2d pallet (%.2f, %+.2f, %+.2f): %s, longitudinal %+5.1f mm, lateral %+4.1f mm, "
        "heading %+.2f deg, %d breaks, %d resumes, %d restarts%s%s\n",
        i, options[i].pallet.x, options[i].pallet.y, options[i].pallet.theta,
        r.status.ok() ? r.final_state_name().c_str() : r.status.error_message().c_str(),
        1e3 * r.longitudinal_error, 1e3 * r.lateral_error, RadToDeg(r.heading_error), r.link_breaks,
        r.resumes, r.restarts,
        r.link_breaks > 0 ? (", path again after " + std::to_string(recovery) + " s").c_str() : "",
        in ? "" : (r.reason.empty() ? "  (outside the bars)" : ("  (" + r.reason + ")").c_str()));
  }
  std::printf(
      "replica failover: %d trucks, %d docked, %d within the bars, %d lost, %d stuck; %d started "
      "over on another replica, %d resumed; worst |longitudinal| %.1f mm, |lateral| %.1f mm, "
      "|heading| %.2f deg; worst time from the kill to a new path %.2f s; all ended %.1f s after "
      "the start\n",
      trucks, docked, within, lost, stuck, restarted, resumed, 1e3 * worst_longitudinal,
      1e3 * worst_lateral, RadToDeg(worst_heading), worst_recovery, last_end);
  EXPECT_EQ(stuck, 0);
  EXPECT_EQ(lost, 0);
  EXPECT_EQ(within, trucks);
  // The lost replica's trucks started over elsewhere (a drained replica's
  // too, those still docking when its drain ended).
  EXPECT_GE(restarted, 1);
  // haproxy took the dead replica out.
  EXPECT_EQ(haproxy.CountUp(), kReplicas - 1) << haproxy.Stat();
  haproxy.Stop();
  for (int i = 0; i < kReplicas; ++i)
    if (i != victim) replicas[i]->Stop(SIGTERM, 10.0);
}

TEST(ReplicaFailoverTest, EveryTruckDocksWhenAReplicaIsKilledMidDocking) {
  RunFleetThroughALostReplica(SIGKILL);
}

// A rolling update or the autoscaler: SIGTERM, the replica drains
// (docs/operations.md, "Several replicas behind a load balancer").
TEST(ReplicaFailoverTest, EveryTruckDocksWhenAReplicaIsDrainedMidDocking) {
  RunFleetThroughALostReplica(SIGTERM);
}

}  // namespace
}  // namespace palletdock
