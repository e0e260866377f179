// palletdock_soak: a soak and fault run against palletdockd on loopback, for
// a person to run longer than the test suite does (every phase is bounded in
// count and time). It starts the built palletdockd itself, on free loopback
// ports, and prints RSS and latency figures per phase:
//
//   idle      Localize latency of a simulated EUR scene (median, p99)
//   models    N distinct client models (model_definition): RSS after, cache bytes
//   images    S Dock streams each sending K images of the largest allowed size
//   latency   issue 15's isolation bar, in R rounds: another truck's Localize
//             timed alone (idle median), then while one client sends the most
//             expensive Localize the limits allow from C concurrent calls in a
//             loop (loaded p50/p99), health checked every 50 ms meanwhile;
//             PASS when loaded p99 <= 3x idle median and health max <= 100 ms
//   faults    HTTP junk on /metrics, malformed protobuf, SIGTERM with calls in
//             flight (exit status)
//   probes    issue 26's probes, P rounds (--probe-rounds): WebSocket
//             upgrades, idle / half-sent / non-reading HTTP connections with
//             a timed scrape, a foreign Host, odometry x = 1e62, an 8 MB
//             DockCancel reason, a PNG decoding to 4096 x 4096, 40 Dock
//             streams on one connection, connections without an HTTP/2
//             preface; health checked every 50 ms throughout. PASS when the
//             server lived, every probe got its answer, /fleet.json parsed,
//             health max <= 100 ms and RSS stayed under --rss-limit-mb
// In the latency phase the other truck, the expensive client and the health
// checker each have a connection of their own, as separate trucks do.
//
// Usage: palletdock_soak [--phases idle,models,images,latency,faults,probes]
//                        [--probe-rounds P] [--expensive-images yes: in the
//                        latency phase the expensive client sends small PNGs
//                        that decode to 4096 x 4096 instead of huge scans]
//                        [--models N] [--streams S] [--images K]
//                        [--calls N] [--expensive-seconds T]
//                        [--expensive-callers C] [--expensive-scans N]
//                        [--rounds R]
//                        [--config FILE] [--rss-limit-mb M]
//                        [--palletdockd PATH (another build, to compare)]
// The latency bar alone, as the lead reruns it on a quiet machine:
//   palletdock_soak --phases latency --rounds 3
#include <arpa/inet.h>
#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>
#include <grpcpp/impl/codegen/client_unary_call.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <future>
#include <memory>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "client/lib/metrics_scrape.h"
#include "client/lib/palletdock_client.h"
#include "core/common/random.h"
#include "core/geometry/angle.h"
#include "core/sim/lidar_simulator.h"
#include "core/sim/scanner.h"
#include "core/sim/scene_generator.h"
#include "proto/convert/calibration_adapter.h"
#include "proto/convert/localize_adapter.h"
#include "proto/convert/pose_adapter.h"
#include "tests/server/server_process.h"

namespace palletdock {
namespace {

using Clock = std::chrono::steady_clock;

double Since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// VmRSS or VmHWM (peak) of `pid`, MiB.
double MemoryMib(pid_t pid, const char* field) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind(field, 0) == 0) return std::atof(line.c_str() + std::strlen(field)) / 1024.0;
  }
  return -1.0;
}

double Percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  return values[std::min(values.size() - 1, static_cast<size_t>(p * values.size()))];
}

v1::LocalizeCall SceneCall(int k) {
  const StatusOr<GeneratedScene> scene = GenerateScene(SceneKind::kClean, 9000 + k);
  LocalizeRequest r;
  r.scans = *SimulateScans(scene->scene, SickS3000(), 5, Rng::Derive(9000 + k, 1));
  r.prior = scene->prior;
  r.search = scene->search;
  v1::LocalizeCall call;
  *call.mutable_request() = RequestToProto(r, "euro");
  return call;
}

// `blocks` blocks spread over a 2.9 x 2.9 m square, shifted by `variant` so
// that each variant is a model of its own geometry.
v1::PalletModel ClientModel(int variant, int blocks) {
  v1::PalletModel model;
  model.set_name("client-" + std::to_string(variant));
  model.set_symmetric_half_turn(false);
  const int side = static_cast<int>(std::ceil(std::sqrt(blocks)));
  const double step = 2.8 / std::max(1, side - 1);
  // Within limits.max_model_extent (3 m): 1000 geometries from shifts below 0.1 m.
  const double shift = 0.0005 * (variant % 200);
  const double depth_shift = 0.02 * ((variant / 200) % 5);
  for (int i = 0; i < blocks; ++i) {
    v1::PalletBlock* b = model.add_blocks();
    b->set_x(0.05 + (i / side) * step + (i / side > 0 ? depth_shift : 0.0));
    b->set_y(-1.4 + (i % side) * step + (i == 0 ? 0.0 : shift));
    b->set_depth(0.1);
    b->set_width(0.1);
  }
  return model;
}

struct Args {
  std::set<std::string> phases = {"idle", "models", "images", "latency", "faults"};
  int models = 1000;
  int streams = 200;
  int images = 3;
  int calls = 200;
  double expensive_seconds = 20.0;
  int expensive_callers = 2;
  int expensive_scans = 100;
  int rounds = 1;
  int probe_rounds = 10;
  bool expensive_images = false;  // the expensive client sends LargeImageCall
  double rss_limit_mb = 1024.0;
  std::string config;
  std::string palletdockd;  // another binary than the built one
  bool Has(const char* phase) const { return phases.count(phase) != 0; }
};

// The 1, 5 and 15 minute load averages: timings on a shared machine mean
// little without them.
std::string LoadAverage() {
  std::ifstream in("/proc/loadavg");
  double one = 0.0, five = 0.0, fifteen = 0.0;
  in >> one >> five >> fifteen;
  char text[64];
  std::snprintf(text, sizeof(text), "%.2f %.2f %.2f", one, five, fifteen);
  return text;
}

// The most expensive Localize the default limits allow: 100 scans of 10000
// beams (limits.max_scans_per_request, max_beams_per_scan), 1000 Monte
// Carlo samples (max_monte_carlo_samples), a 20 m search window and a new
// 64-block client model of 2.9 x 2.9 m (max_model_blocks,
// max_model_extent) with each call, so that each needs its distance field
// built.
// `scans` < 100 sends fewer scans (a smaller message, the same Monte Carlo
// work per beam), to tell the cost of receiving 8 MB from that of the work.
v1::LocalizeCall ExpensiveCall(int scans) {
  LocalizeRequest r;
  std::mt19937 noise(7);
  std::uniform_real_distribution<double> range(0.5, 10.0);
  LaserScan scan;
  scan.angle_min = -3.1;
  scan.angle_increment = 6.2 / 10000;
  scan.range_min = 0.05;
  scan.range_max = 30.0;
  for (int i = 0; i < 10000; ++i) scan.ranges.push_back(range(noise));
  r.scans.assign(scans, scan);
  r.prior = Pose2d{3.0, 0.0, 0.0};
  r.search = {20.0, kPi};
  v1::LocalizeCall call;
  *call.mutable_request() = RequestToProto(r, "euro");
  call.mutable_request()->clear_model();
  call.set_monte_carlo_samples(1000);
  return call;
}

// A cheap scan with a small PNG that decodes to 4096 x 4096 (issue 26, row 5).
v1::LocalizeCall LargeImageCall() {
  std::vector<uchar> png;
  cv::imencode(".png", cv::Mat(4096, 4096, CV_8UC3, cv::Scalar(40, 80, 120)), png);
  CameraCalibration camera;
  camera.image_width = 4096;
  camera.image_height = 4096;
  camera.camera_matrix << 2048.0, 0.0, 2048.0, 0.0, 2048.0, 2048.0, 0.0, 0.0, 1.0;
  v1::LocalizeCall call = SceneCall(0);
  call.mutable_image()->set_data(std::string(png.begin(), png.end()));
  *call.mutable_calibration() = CalibrationToProto(camera);
  return call;
}

void PrintLatency(const char* label, const std::vector<double>& seconds) {
  std::printf("%-10s %5zu calls  median %7.2f ms  p99 %7.2f ms  max %7.2f ms\n", label,
              seconds.size(), 1e3 * Percentile(seconds, 0.5), 1e3 * Percentile(seconds, 0.99),
              1e3 * Percentile(seconds, 1.0));
}

// Issue 15's latency bar, one round: the other truck's Localize alone, then
// while the expensive client keeps `callers` of the most expensive calls in
// flight. Returns whether the round met both bars.
bool LatencyRound(const Args& args, int round, const testing::ServerProcess& server,
                  const std::vector<v1::LocalizeCall>& scenes) {
  // Each a connection of its own, as separate trucks have.
  client::PalletdockClient truck(server.address(), {}, client::Connection::kOwn);
  client::PalletdockClient attacker(server.address(), {}, client::Connection::kOwn);
  client::PalletdockClient checker(server.address(), {}, client::Connection::kOwn);
  truck.WaitForConnected(10.0);
  attacker.WaitForConnected(10.0);
  checker.WaitForConnected(10.0);
  auto timed_calls = [&](int count, std::vector<double>* seconds, int* failed,
                         const std::atomic<bool>* stop) {
    for (int i = 0; i < count && !(stop != nullptr && stop->load()); ++i) {
      v1::LocalizeReply reply;
      const auto t = Clock::now();
      if (truck.Localize(scenes[i % scenes.size()], &reply, 30.0).ok())
        seconds->push_back(Since(t));
      else
        ++*failed;
    }
  };
  std::vector<double> warm, idle, loaded;
  int failed = 0;
  const std::string load_before = LoadAverage();
  timed_calls(20, &warm, &failed, nullptr);  // connection, caches, CPU frequency
  timed_calls(args.calls, &idle, &failed, nullptr);
  const double idle_median = Percentile(idle, 0.5);

  const std::string metrics_before = testing::MetricsText(server.metrics_port());
  std::atomic<bool> stop{false};
  std::atomic<int> expensive_ok{0}, expensive_other{0};
  std::atomic<int> expensive_variant{100000 + 1000 * round};
  std::vector<std::thread> expensive;
  for (int c = 0; c < args.expensive_callers; ++c) {
    expensive.emplace_back([&] {
      v1::LocalizeCall call =
          args.expensive_images ? LargeImageCall() : ExpensiveCall(args.expensive_scans);
      while (!stop) {
        if (!args.expensive_images)
          *call.mutable_model_definition() = ClientModel(expensive_variant++, 64);
        v1::LocalizeReply reply;
        const grpc::Status status = attacker.Localize(call, &reply, 10.0);
        (status.ok() ? expensive_ok : expensive_other)++;
        // A refused call (expensive lane full) is retried after a pause, as
        // the README asks of RESOURCE_EXHAUSTED.
        if (status.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED)
          std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
    });
  }
  std::vector<double> health;
  int health_failed = 0;
  std::thread health_thread([&] {
    while (!stop) {
      bool serving = false;
      const auto t = Clock::now();
      if (checker.CheckHealth(&serving, 5.0).ok() && serving)
        health.push_back(Since(t));
      else
        ++health_failed;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  });
  // The expensive calls are under way (sent, parsed, running) before timing.
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  std::thread deadline([&] {
    const auto end = Clock::now() + std::chrono::duration<double>(args.expensive_seconds);
    while (!stop && Clock::now() < end) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    stop = true;
  });
  int loaded_failed = 0;
  timed_calls(1 << 30, &loaded, &loaded_failed, &stop);
  deadline.join();
  for (std::thread& t : expensive) t.join();
  health_thread.join();
  const std::string metrics_after = testing::MetricsText(server.metrics_port());
  auto delta = [&](const char* name) {
    return testing::MetricSum(metrics_after, name, {}) -
           testing::MetricSum(metrics_before, name, {});
  };

  const double p50 = Percentile(loaded, 0.5), p99 = Percentile(loaded, 0.99);
  const double ratio = idle_median > 0.0 ? p99 / idle_median : 0.0;
  const double health_max = Percentile(health, 1.0);
  const bool latency_ok = !loaded.empty() && ratio <= 3.0 && loaded_failed == 0;
  const bool health_ok = !health.empty() && health_max <= 0.100 && health_failed == 0;
  std::printf("latency round %d/%d (load average before %s, after %s)\n", round + 1, args.rounds,
              load_before.c_str(), LoadAverage().c_str());
  std::printf("  other truck idle      %5zu calls  median %7.2f ms  p99 %7.2f ms  max %7.2f ms\n",
              idle.size(), 1e3 * idle_median, 1e3 * Percentile(idle, 0.99),
              1e3 * Percentile(idle, 1.0));
  std::printf(
      "  other truck loaded    %5zu calls  p50    %7.2f ms  p99 %7.2f ms  max %7.2f ms  "
      "(%d failed)\n",
      loaded.size(), 1e3 * p50, 1e3 * p99, 1e3 * Percentile(loaded, 1.0), loaded_failed);
  std::printf(
      "  expensive client      %d concurrent calls (%d x 10000 beams, 1000 samples, or a "
      "4096 x 4096 image with --expensive-images) for "
      "%.0f s: %d OK, %d not OK (deadline 10 s); %.0f sent to the expensive lane, %.0f "
      "refused\n",
      args.expensive_callers, args.expensive_scans, args.expensive_seconds, expensive_ok.load(),
      expensive_other.load(), delta("palletdock_work_expensive_total"),
      delta("palletdock_work_rejected_total"));
  std::printf("  health                %5zu checks max %7.2f ms  p99 %7.2f ms  (%d failed)\n",
              health.size(), 1e3 * health_max, 1e3 * Percentile(health, 0.99), health_failed);
  std::printf(
      "  RESULT loaded p99 / idle median = %.2f (bar <= 3): %s; health max %.1f ms "
      "(bar <= 100): %s\n",
      ratio, latency_ok ? "PASS" : "FAIL", 1e3 * health_max, health_ok ? "PASS" : "FAIL");
  return latency_ok && health_ok;
}

// Raw loopback sockets for the probes.
int ConnectTo(int port) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<uint16_t>(port));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) != 0) {
    close(fd);
    return -1;
  }
  return fd;
}

std::string Exchange(int port, const std::string& request) {
  const int fd = ConnectTo(port);
  if (fd < 0) return "";
  timeval timeout{5, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof(timeout));
  (void)!send(fd, request.data(), request.size(), MSG_NOSIGNAL);
  std::string answer;
  char buffer[65536];
  for (ssize_t n; (n = read(fd, buffer, sizeof(buffer))) > 0;) answer.append(buffer, n);
  close(fd);
  return answer;
}

v1::DockStart ProbeStart(const std::string& truck) {
  v1::DockStart start;
  start.set_truck_id(truck);
  *start.mutable_pallet_prior() = PoseToProto({3.0, 0.4, 0.1});
  return start;
}

// Issue 26's probes in `args.probe_rounds` rounds (see the comment at the top).
bool ProbeRounds(const Args& args, const testing::ServerProcess& server, bool* within) {
  const pid_t pid = server.pid();
  const int http = server.metrics_port();
  const int grpc_port = std::atoi(server.address().substr(server.address().rfind(':') + 1).c_str());
  client::BackoffOptions once;
  once.max_attempts = 1;
  std::atomic<bool> stop{false};
  std::vector<double> health;
  int health_failed = 0;
  std::atomic<double> round_health_max{0.0};
  std::thread health_thread([&] {
    client::PalletdockClient checker(server.address(), {}, client::Connection::kOwn);
    checker.WaitForConnected(5.0);
    while (!stop) {
      bool serving = false;
      const auto t = Clock::now();
      if (checker.CheckHealth(&serving, 5.0).ok() && serving) {
        health.push_back(Since(t));
        round_health_max = std::max(round_health_max.load(), health.back());
      } else {
        ++health_failed;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  });
  std::vector<uchar> png;
  cv::imencode(".png", cv::Mat(4096, 4096, CV_8UC3, cv::Scalar(40, 80, 120)), png);
  CameraCalibration camera;
  camera.image_width = 4096;
  camera.image_height = 4096;
  camera.camera_matrix << 2048.0, 0.0, 2048.0, 0.0, 2048.0, 2048.0, 0.0, 0.0, 1.0;
  v1::LocalizeCall image_call = SceneCall(0);
  image_call.mutable_image()->set_data(std::string(png.begin(), png.end()));
  *image_call.mutable_calibration() = CalibrationToProto(camera);
  const std::string upgrade =
      "GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n\r\n";
  bool ok = true;
  double scrape_max = 0.0, rss_first = 0.0, rss_max = 0.0;
  const auto started = Clock::now();
  auto fail = [&](int round, const std::string& what) {
    std::printf("  round %d: FAIL %s\n", round, what.c_str());
    ok = false;
  };
  for (int round = 0; round < args.probe_rounds && ok; ++round) {
    std::vector<int> held;
    for (int i = 0; i < 3; ++i) held.push_back(ConnectTo(http));  // idle
    for (int i = 0; i < 2; ++i) {                                 // half a header
      held.push_back(ConnectTo(http));
      (void)!send(held.back(), "GET /metrics HTTP/1.1\r\nHo", 25, MSG_NOSIGNAL);
    }
    for (int i = 0; i < 2; ++i) {  // asks and never reads
      held.push_back(ConnectTo(http));
      const std::string ask = "GET /fleet.js HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
      (void)!send(held.back(), ask.data(), ask.size(), MSG_NOSIGNAL);
    }
    for (int i = 0; i < 20; ++i) held.push_back(ConnectTo(grpc_port));  // no HTTP/2 preface
    if (Exchange(http, upgrade).rfind("HTTP/1.1 400", 0) != 0) fail(round, "WebSocket upgrade");
    if (Exchange(http, "GET /fleet.json HTTP/1.1\r\nHost: attacker.example\r\n\r\n")
            .rfind("HTTP/1.1 421", 0) != 0)
      fail(round, "foreign Host");
    const auto scrape_start = Clock::now();
    std::string text, error;
    if (!client::ScrapeMetrics("127.0.0.1:" + std::to_string(http), &text, &error, 10.0))
      fail(round, "scrape: " + error);
    const double scrape = Since(scrape_start);
    scrape_max = std::max(scrape_max, scrape);
    client::PalletdockClient truck(server.address(), {}, client::Connection::kOwn);
    {
      std::unique_ptr<client::DockStream> stream;
      v1::DockResponse first;
      if (truck.OpenDock(ProbeStart("probe-huge"), once, &stream, &first).ok()) {
        v1::DockRequest odometry;
        odometry.mutable_odometry()->set_stamp(1.0);
        v1::Posture* p = odometry.mutable_odometry()->mutable_posture();
        p->set_x(1e62);
        p->set_y(0.0);
        p->set_theta(0.0);
        p->set_kappa(0.0);
        stream->Send(odometry);
        v1::DockResponse response;
        while (stream->Read(&response)) {
        }
        if (stream->Finish().error_code() != grpc::StatusCode::INVALID_ARGUMENT)
          fail(round, "odometry x = 1e62 not refused");
      } else {
        fail(round, "Dock start");
      }
    }
    {
      std::unique_ptr<client::DockStream> stream;
      v1::DockResponse first;
      if (truck.OpenDock(ProbeStart("probe-cancel"), once, &stream, &first).ok()) {
        v1::DockRequest cancel;
        cancel.mutable_cancel()->set_reason(std::string(8 << 20, 'r'));
        stream->Send(cancel);
        stream->CloseSend();
        v1::DockResponse response;
        while (stream->Read(&response)) {
        }
        stream->Finish();
      }
    }
    {
      v1::LocalizeReply reply;
      const grpc::Status status = truck.Localize(image_call, &reply, 60.0);
      if (!status.ok() && status.error_code() != grpc::StatusCode::RESOURCE_EXHAUSTED)
        fail(round, "large image: " + status.error_message());
    }
    {
      client::PalletdockClient squatter(server.address(), {}, client::Connection::kOwn);
      std::vector<std::unique_ptr<client::DockStream>> streams;
      int refused = 0;
      for (int i = 0; i < 40; ++i) {
        std::unique_ptr<client::DockStream> stream;
        v1::DockResponse first;
        if (squatter.OpenDock(ProbeStart("squat-" + std::to_string(i)), once, &stream, &first).ok())
          streams.push_back(std::move(stream));
        else
          ++refused;
      }
      if (refused == 0) fail(round, "one connection took 40 Dock slots");
      for (auto& stream : streams) {
        v1::DockRequest cancel;
        cancel.mutable_cancel()->set_reason("probe over");
        stream->Send(cancel);
        stream->CloseSend();
        v1::DockResponse response;
        while (stream->Read(&response)) {
        }
        stream->Finish();
      }
    }
    const std::string fleet =
        Exchange(http, "GET /fleet.json HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n");
    const size_t body = fleet.find("\r\n\r\n");
    google::protobuf::Struct parsed;
    if (body == std::string::npos ||
        !google::protobuf::util::JsonStringToMessage(fleet.substr(body + 4), &parsed).ok())
      fail(round, "/fleet.json does not parse");
    for (int fd : held)
      if (fd >= 0) close(fd);
    if (kill(pid, 0) != 0) fail(round, "the server died");
    const double rss = MemoryMib(pid, "VmRSS:");
    if (round == 0) rss_first = rss;
    rss_max = std::max(rss_max, rss);
    if (rss > args.rss_limit_mb) *within = false;
    std::printf(
        "  round %3d  %6.1f s  RSS %7.1f MiB  scrape %6.1f ms  fleet.json %zu B  health max "
        "%6.1f ms  load %s\n",
        round, Since(started), rss, 1e3 * scrape, fleet.size(),
        1e3 * round_health_max.exchange(0.0), LoadAverage().c_str());
  }
  stop = true;
  health_thread.join();
  const double health_max = Percentile(health, 1.0);
  const bool health_ok = !health.empty() && health_max <= 0.100 && health_failed == 0;
  std::printf(
      "probes     %d rounds in %.0f s: RSS first %.1f MiB, max %.1f MiB, last %.1f MiB; "
      "slowest scrape %.1f ms; health %zu checks, max %.1f ms, p99 %.1f ms, %d failed: %s\n",
      args.probe_rounds, Since(started), rss_first, rss_max, MemoryMib(pid, "VmRSS:"),
      1e3 * scrape_max, health.size(), 1e3 * health_max, 1e3 * Percentile(health, 0.99),
      health_failed, ok && health_ok ? "PASS" : "FAIL");
  return ok && health_ok;
}

int Run(const Args& args) {
  testing::ServerProcess server;
  std::string error;
  std::vector<std::string> flags = {"--workers", "2"};
  if (!args.config.empty()) flags.insert(flags.end(), {"--config", args.config});
  if (!args.palletdockd.empty()) server.set_binary(args.palletdockd);
  if (!server.Start(flags, &error)) {
    std::fprintf(stderr, "soak: %s\n", error.c_str());
    return 1;
  }
  const pid_t pid = server.pid();
  client::PalletdockClient client(server.address());
  client.WaitForConnected(10.0);
  std::printf("palletdockd pid %d on %s (--workers 2%s); RSS at start %.1f MiB; load average %s\n",
              pid, server.address().c_str(),
              args.config.empty() ? "" : (" --config " + args.config).c_str(),
              MemoryMib(pid, "VmRSS:"), LoadAverage().c_str());
  bool within = true;
  bool latency = true;
  std::vector<v1::LocalizeCall> scenes;
  for (int k = 0; k < 8; ++k) scenes.push_back(SceneCall(k));

  if (args.Has("idle")) {
    std::vector<double> idle;
    for (int i = 0; i < args.calls; ++i) {
      v1::LocalizeReply reply;
      const auto t = Clock::now();
      if (client.Localize(scenes[i % scenes.size()], &reply, 30.0).ok()) idle.push_back(Since(t));
    }
    PrintLatency("idle", idle);
  }

  if (args.Has("models")) {
    int refused = 0;
    const auto models_start = Clock::now();
    for (int m = 0; m < args.models; ++m) {
      v1::LocalizeCall call = scenes[m % scenes.size()];
      call.mutable_request()->clear_model();
      *call.mutable_model_definition() = ClientModel(m, 9);
      call.mutable_model_definition()->set_name("client-" + std::to_string(m));
      v1::LocalizeReply reply;
      const grpc::Status status = client.Localize(call, &reply, 30.0);
      if (!status.ok() && refused++ == 0)
        std::printf("           first error: %s\n", status.error_message().c_str());
    }
    const double models_rss = MemoryMib(pid, "VmRSS:");
    std::printf(
        "models     %d distinct client models in %.1f s (%d not OK): RSS %.1f MiB, peak %.1f MiB, "
        "cache %.1f MiB\n",
        args.models, Since(models_start), refused, models_rss, MemoryMib(pid, "VmHWM:"),
        testing::MetricSum(testing::MetricsText(server.metrics_port()),
                           "palletdock_distance_field_cache_bytes", {}) /
            (1 << 20));
    within = within && MemoryMib(pid, "VmHWM:") < args.rss_limit_mb;
  }

  if (args.Has("images")) {
    // One connection per 25 streams: trucks each have their own, and
    // limits.max_streams_per_connection (32) refuses more on one.
    std::vector<std::unique_ptr<client::PalletdockClient>> truck_clients;
    for (int c = 0; c < (args.streams + 24) / 25; ++c)
      truck_clients.push_back(std::make_unique<client::PalletdockClient>(
          server.address(), client::TlsOptions{}, client::Connection::kOwn));
    // images: the largest calibration a session may keep one image of
    // (limits.max_session_image_bytes 32 MiB: 3840 x 2912 x 3 bytes) and PNGs
    // just under limits.max_stream_image_bytes (1 MiB), noise in one corner.
    const int width = 3840, height = 2912;
    cv::Mat pixels = cv::Mat::zeros(height, width, CV_8UC3);
    std::mt19937 random(3);
    int patch = 600;
    std::vector<uchar> png;
    for (;; patch -= 20) {
      cv::Mat corner = pixels(cv::Rect(0, 0, patch, patch));
      for (int r = 0; r < patch; ++r)
        for (int c = 0; c < patch * 3; ++c) corner.ptr<uchar>(r)[c] = random() & 0xff;
      cv::imencode(".png", pixels, png);
      if (png.size() < (1u << 20) - 4096) break;
      pixels.setTo(0);
    }
    CameraCalibration camera;
    camera.image_width = width;
    camera.image_height = height;
    camera.camera_matrix << 2000.0, 0.0, 0.5 * width, 0.0, 2000.0, 0.5 * height, 0.0, 0.0, 1.0;
    v1::DockRequest image;
    image.mutable_image()->mutable_image()->set_data(std::string(png.begin(), png.end()));
    std::atomic<bool> sampling{true};
    std::atomic<double> peak{0.0};
    std::thread sampler([&] {
      while (sampling) {
        peak = std::max(peak.load(), MemoryMib(pid, "VmRSS:"));
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
    });
    std::atomic<int> opened{0}, sent{0};
    const auto images_start = Clock::now();
    std::vector<std::thread> trucks;
    for (int s = 0; s < args.streams; ++s) {
      trucks.emplace_back([&, s] {
        v1::DockStart start;
        start.set_truck_id("soak-" + std::to_string(s));
        *start.mutable_pallet_prior() = PoseToProto({3.0, 0.0, 0.0});
        *start.mutable_calibration() = CalibrationToProto(camera);
        std::unique_ptr<client::DockStream> stream;
        v1::DockResponse first;
        client::BackoffOptions once;
        once.max_attempts = 1;
        if (!truck_clients[s / 25]->OpenDock(start, once, &stream, &first).ok()) return;
        ++opened;
        for (int k = 0; k < args.images; ++k) {
          v1::DockRequest request = image;
          request.mutable_image()->set_stamp(k * 0.1);
          if (stream->Send(request)) ++sent;
        }
        stream->CloseSend();
        v1::DockResponse response;
        while (stream->Read(&response)) {
        }
        stream->Finish();
      });
    }
    for (std::thread& t : trucks) t.join();
    sampling = false;
    sampler.join();
    const std::string metrics = testing::MetricsText(server.metrics_port());
    std::printf(
        "images     %d/%d streams, %d images of %zu bytes (%d x %d) in %.1f s: peak RSS "
        "%.1f MiB, after %.1f MiB, dropped %.0f\n",
        opened.load(), args.streams, sent.load(), png.size(), width, height, Since(images_start),
        peak.load(), MemoryMib(pid, "VmRSS:"),
        testing::MetricSum(metrics, "palletdock_images_dropped_total", {}));
    within = within && peak.load() < args.rss_limit_mb;
  }

  if (args.Has("latency")) {
    for (int round = 0; round < args.rounds; ++round)
      latency = LatencyRound(args, round, server, scenes) && latency;
    std::printf("latency    RSS %.1f MiB, peak %.1f MiB\n", MemoryMib(pid, "VmRSS:"),
                MemoryMib(pid, "VmHWM:"));
  }

  bool probes = true;
  if (args.Has("probes")) probes = ProbeRounds(args, server, &within);

  int exit_status = 0;
  if (args.Has("faults")) {
    client::PalletdockClient& truck = client;
    // faults
    std::string junk, answer;
    for (const char* path : {"/", "/favicon.ico"}) {
      testing::RunCommand("curl -s -o /dev/null -w '%{http_code}' http://127.0.0.1:" +
                              std::to_string(server.metrics_port()) + path,
                          &answer);
      junk += std::string(path) + " " + answer + " ";
    }
    auto channel = grpc::CreateChannel(server.address(), grpc::InsecureChannelCredentials());
    grpc::Slice slice(std::string("\xff\xff\xff\xff\x0f"));
    grpc::ByteBuffer request(&slice, 1), response;
    grpc::ClientContext context;
    const grpc::Status malformed =
        grpc::internal::BlockingUnaryCall<grpc::ByteBuffer, grpc::ByteBuffer>(
            channel.get(),
            grpc::internal::RpcMethod("/palletdock.v1.Palletdock/Localize",
                                      grpc::internal::RpcMethod::NORMAL_RPC),
            &context, request, &response);
    std::vector<std::future<grpc::Status>> in_flight;
    for (int i = 0; i < 4; ++i)
      in_flight.push_back(std::async(std::launch::async, [&] {
        v1::LocalizeReply reply;
        v1::LocalizeCall call = scenes[0];
        call.set_monte_carlo_samples(1000);
        return truck.Localize(call, &reply, 30.0);
      }));
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    exit_status = server.Stop(SIGTERM, 60.0);
    for (auto& f : in_flight) f.get();
    std::printf(
        "faults     GET / and /favicon.ico: %s; malformed Localize: %d; SIGTERM with 4 "
        "calls in flight: exit %d\n",
        junk.c_str(), static_cast<int>(malformed.error_code()), exit_status);
  } else {
    exit_status = server.Stop(SIGTERM, 60.0);
  }
  std::printf("RSS within %.0f MiB: %s\n", args.rss_limit_mb, within ? "yes" : "NO");
  if (args.Has("latency"))
    std::printf("latency bars (every round): %s\n", latency ? "PASS" : "FAIL");
  if (args.Has("probes")) std::printf("probes (every round): %s\n", probes ? "PASS" : "FAIL");
  return within && latency && probes && exit_status == 0 ? 0 : 1;
}

}  // namespace
}  // namespace palletdock

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // each figure as it is measured, also into a pipe
  palletdock::Args args;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    const char* value = argv[i + 1];
    if (flag == "--models")
      args.models = std::atoi(value);
    else if (flag == "--streams")
      args.streams = std::atoi(value);
    else if (flag == "--images")
      args.images = std::atoi(value);
    else if (flag == "--calls")
      args.calls = std::atoi(value);
    else if (flag == "--expensive-seconds")
      args.expensive_seconds = std::atof(value);
    else if (flag == "--expensive-callers")
      args.expensive_callers = std::atoi(value);
    else if (flag == "--expensive-scans")
      args.expensive_scans = std::atoi(value);
    else if (flag == "--rounds")
      args.rounds = std::atoi(value);
    else if (flag == "--expensive-images")
      args.expensive_images = std::string(value) == "yes";
    else if (flag == "--probe-rounds")
      args.probe_rounds = std::atoi(value);
    else if (flag == "--phases") {
      args.phases.clear();
      std::stringstream list(value);
      for (std::string phase; std::getline(list, phase, ',');) {
        if (phase != "idle" && phase != "models" && phase != "images" && phase != "latency" &&
            phase != "faults" && phase != "probes") {
          std::fprintf(stderr,
                       "palletdock_soak: --phases: unknown phase '%s' (idle, models, images, "
                       "latency, faults, probes)\n",
                       phase.c_str());
          return 2;
        }
        args.phases.insert(phase);
      }
    } else if (flag == "--rss-limit-mb")
      args.rss_limit_mb = std::atof(value);
    else if (flag == "--config")
      args.config = value;
    else if (flag == "--palletdockd")
      args.palletdockd = value;
    else {
      std::fprintf(stderr, "palletdock_soak: unknown flag %s (see the comment at the top)\n",
                   argv[i]);
      return 2;
    }
  }
  // Bounded: counts and times are capped whatever is asked.
  args.models = std::clamp(args.models, 0, 100000);
  args.streams = std::clamp(args.streams, 1, 1000);
  args.images = std::clamp(args.images, 0, 100);
  args.calls = std::clamp(args.calls, 10, 100000);
  args.expensive_seconds = std::clamp(args.expensive_seconds, 1.0, 3600.0);
  args.expensive_callers = std::clamp(args.expensive_callers, 1, 16);
  args.expensive_scans = std::clamp(args.expensive_scans, 1, 100);
  args.rounds = std::clamp(args.rounds, 1, 20);
  args.probe_rounds = std::clamp(args.probe_rounds, 1, 1000);
  return palletdock::Run(args);
}
