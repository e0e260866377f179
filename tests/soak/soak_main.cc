// palletdock_soak: a soak and fault run against palletdockd on loopback, for
// a person to run longer than the test suite does (every phase is bounded in
// count and time). It starts the built palletdockd itself, on free loopback
// ports, and prints RSS and latency figures per phase:
//
//   idle      Localize latency of a simulated EUR scene (median, p99)
//   models    N distinct client models (model_definition): RSS after, cache bytes
//   images    S Dock streams each sending K images of the largest allowed size
//   expensive the most expensive Localize the limits allow, sent in a loop,
//             while another truck's Localize and health checks are timed
//   faults    HTTP junk on /metrics, malformed protobuf, SIGTERM with calls in
//             flight (exit status)
//
// Usage: palletdock_soak [--models N] [--streams S] [--images K]
//                        [--calls N] [--expensive-seconds T] [--config FILE]
//                        [--rss-limit-mb M]
#include <grpcpp/impl/codegen/client_unary_call.h>
#include <signal.h>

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
#include <string>
#include <thread>
#include <vector>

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
  int models = 1000;
  int streams = 200;
  int images = 3;
  int calls = 200;
  double expensive_seconds = 20.0;
  double rss_limit_mb = 1024.0;
  std::string config;
};

void PrintLatency(const char* label, const std::vector<double>& seconds) {
  std::printf("%-10s %5zu calls  median %7.2f ms  p99 %7.2f ms  max %7.2f ms\n", label,
              seconds.size(), 1e3 * Percentile(seconds, 0.5), 1e3 * Percentile(seconds, 0.99),
              1e3 * Percentile(seconds, 1.0));
}

int Run(const Args& args) {
  testing::ServerProcess server;
  std::string error;
  std::vector<std::string> flags = {"--workers", "2"};
  if (!args.config.empty()) flags.insert(flags.end(), {"--config", args.config});
  if (!server.Start(flags, &error)) {
    std::fprintf(stderr, "soak: %s\n", error.c_str());
    return 1;
  }
  const pid_t pid = server.pid();
  client::PalletdockClient client(server.address());
  client.WaitForConnected(10.0);
  std::printf("palletdockd pid %d on %s; RSS at start %.1f MiB\n", pid, server.address().c_str(),
              MemoryMib(pid, "VmRSS:"));
  bool within = true;

  // idle
  std::vector<v1::LocalizeCall> scenes;
  for (int k = 0; k < 8; ++k) scenes.push_back(SceneCall(k));
  std::vector<double> idle;
  for (int i = 0; i < args.calls; ++i) {
    v1::LocalizeReply reply;
    const auto t = Clock::now();
    if (client.Localize(scenes[i % scenes.size()], &reply, 30.0).ok()) idle.push_back(Since(t));
  }
  PrintLatency("idle", idle);
  const double idle_median = Percentile(idle, 0.5);

  // models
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
      "models     %d distinct client models in %.1f s (%d not OK): RSS %.1f MiB, cache %.1f "
      "MiB\n",
      args.models, Since(models_start), refused, models_rss,
      testing::MetricSum(testing::MetricsText(server.metrics_port()),
                         "palletdock_distance_field_cache_bytes", {}) /
          (1 << 20));
  within = within && models_rss < args.rss_limit_mb;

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
      if (!client.OpenDock(start, once, &stream, &first).ok()) return;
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

  // expensive
  std::atomic<bool> stop{false};
  std::atomic<int> expensive_calls{0};
  std::thread expensive([&] {
    LocalizeRequest r;
    std::mt19937 noise(7);
    std::uniform_real_distribution<double> range(0.5, 10.0);
    LaserScan scan;
    scan.angle_min = -3.1;
    scan.angle_increment = 6.2 / 10000;
    scan.range_min = 0.05;
    scan.range_max = 30.0;
    for (int i = 0; i < 10000; ++i) scan.ranges.push_back(range(noise));
    r.scans.assign(100, scan);
    r.prior = Pose2d{3.0, 0.0, 0.0};
    r.search = {20.0, kPi};
    v1::LocalizeCall call;
    *call.mutable_request() = RequestToProto(r, "euro");
    call.mutable_request()->clear_model();
    call.set_monte_carlo_samples(1000);
    for (int m = 0; !stop; ++m) {
      *call.mutable_model_definition() = ClientModel(100000 + m, 64);
      v1::LocalizeReply reply;
      client.Localize(call, &reply, 10.0);
      ++expensive_calls;
    }
  });
  std::vector<double> busy, health;
  std::thread checker([&] {
    while (!stop) {
      bool serving = false;
      const auto t = Clock::now();
      client.CheckHealth(&serving, 5.0);
      health.push_back(Since(t));
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const auto expensive_start = Clock::now();
  for (int i = 0; Since(expensive_start) < args.expensive_seconds; ++i) {
    v1::LocalizeReply reply;
    const auto t = Clock::now();
    if (client.Localize(scenes[i % scenes.size()], &reply, 30.0).ok()) busy.push_back(Since(t));
  }
  stop = true;
  expensive.join();
  checker.join();
  PrintLatency("busy", busy);
  std::printf(
      "           p99 / idle median = %.2f (target <= 3); %d expensive calls; health max "
      "%.1f ms p99 %.1f ms (target <= 100); RSS %.1f MiB, peak %.1f MiB\n",
      Percentile(busy, 0.99) / idle_median, expensive_calls.load(), 1e3 * Percentile(health, 1.0),
      1e3 * Percentile(health, 0.99), MemoryMib(pid, "VmRSS:"), MemoryMib(pid, "VmHWM:"));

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
      return client.Localize(call, &reply, 30.0);
    }));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const int exit_status = server.Stop(SIGTERM, 60.0);
  for (auto& f : in_flight) f.get();
  std::printf(
      "faults     GET / and /favicon.ico: %s; malformed Localize: %d; SIGTERM with 4 "
      "calls in flight: exit %d\n",
      junk.c_str(), static_cast<int>(malformed.error_code()), exit_status);
  std::printf("RSS within %.0f MiB: %s\n", args.rss_limit_mb, within ? "yes" : "NO");
  return within && exit_status == 0 ? 0 : 1;
}

}  // namespace
}  // namespace palletdock

int main(int argc, char** argv) {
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
    else if (flag == "--rss-limit-mb")
      args.rss_limit_mb = std::atof(value);
    else if (flag == "--config")
      args.config = value;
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
  return palletdock::Run(args);
}
