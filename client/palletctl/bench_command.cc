// palletctl bench: a load generator for palletdockd.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "client/lib/palletdock_client.h"
#include "client/palletctl/command_line.h"
#include "client/palletctl/commands.h"
#include "client/palletctl/simulated_truck.h"
#include "client/palletctl/tls_flags.h"
#include "core/common/random.h"
#include "core/localize/localizer.h"
#include "core/model/builtin_models.h"
#include "core/sim/lidar_simulator.h"
#include "core/sim/scene_generator.h"
#include "server/adapters/localize_adapter.h"

namespace palletdock::palletctl {
namespace {

constexpr char kUsage[] =
    "usage: palletctl bench --server HOST:PORT --concurrency N --duration S\n"
    "                       [--rpc localize|dock] [--scenes K] [--no-baseline]\n"
    "\n"
    "Loads a palletdockd server and prints throughput and latency percentiles, with a\n"
    "progress line on stderr while it runs.\n"
    "\n"
    "  --rpc localize  (default) N callers send Localize back to back for S seconds,\n"
    "                  cycling over K seeded simulated scenes (10 scans of a SICK S3000\n"
    "                  each, with a prior; default K = 16). First, unless --no-baseline,\n"
    "                  the same requests run in this process for S seconds on one thread,\n"
    "                  then on one thread per core, and the server's figures are compared\n"
    "                  with both (against all cores: the RPC path's cost, when the server\n"
    "                  runs on this machine).\n"
    "  --rpc dock      N simulated trucks each dock in real time (25 Hz scans, 50 Hz\n"
    "                  odometry) again and again for S seconds; prints command latency\n"
    "                  (odometry sent to command received), messages sent and answered,\n"
    "                  and docking outcomes.\n"
    "  --help          this text\n";

struct Stats {
  std::vector<double> latencies;
  std::map<std::string, int> errors;
};

double Percentile(std::vector<double>& values, double p) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const size_t i = std::min(values.size() - 1, static_cast<size_t>(p * values.size()));
  return values[i];
}

std::vector<LocalizeRequest> Scenes(int count) {
  std::vector<LocalizeRequest> requests;
  for (int k = 0; k < count; ++k) {
    const StatusOr<GeneratedScene> scene = GenerateScene(SceneKind::kClean, 9000 + k);
    if (!scene.ok()) continue;
    LocalizeRequest r;
    r.scans = *SimulateScans(scene->scene, SickS3000(), 10, Rng::Derive(9000 + k, 1));
    r.prior = scene->prior;
    r.search = scene->search;
    requests.push_back(std::move(r));
  }
  return requests;
}

// Runs `body(worker)` on `workers` threads until `seconds` pass, printing
// progress from `done` once a second.
template <typename Body>
double RunFor(int workers, double seconds, const std::atomic<long>& done, Body body) {
  std::atomic<bool> stop{false};
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::thread> threads;
  for (int w = 0; w < workers; ++w) threads.emplace_back([&, w] { body(w, stop); });
  for (;;) {
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::fprintf(stderr, "\r[%5.1f / %.0f s] %ld done, %.1f /s   ", elapsed, seconds, done.load(),
                 done.load() / elapsed);
    if (elapsed >= seconds) break;
  }
  stop = true;
  for (std::thread& t : threads) t.join();
  std::fprintf(stderr, "\n");
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

int BenchLocalize(const std::string& target, const client::TlsOptions& tls, int concurrency,
                  double seconds, int scenes, bool baseline) {
  const std::vector<LocalizeRequest> requests = Scenes(scenes);
  const PalletModel euro = *BuiltinModel("euro");
  // The same requests localized in this process on `threads` threads, one
  // Localizer each: throughput, median and p99 latency.
  struct InProcess {
    double throughput = 0.0, median = 0.0, p99 = 0.0;
  };
  auto run_in_process = [&](int threads) {
    std::vector<std::vector<double>> latencies(threads);
    std::atomic<long> done{0};
    std::fprintf(stderr, "in-process, %d thread%s:\n", threads, threads == 1 ? "" : "s");
    const double elapsed =
        RunFor(threads, seconds, done, [&](int w, const std::atomic<bool>& stop) {
          const Localizer localizer{LocalizerOptions{}};
          for (size_t i = w; !stop; i += threads) {
            const auto t0 = std::chrono::steady_clock::now();
            (void)localizer.Localize(requests[i % requests.size()], euro);
            latencies[w].push_back(
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
            ++done;
          }
        });
    std::vector<double> all;
    for (const std::vector<double>& l : latencies) all.insert(all.end(), l.begin(), l.end());
    return InProcess{done / elapsed, Percentile(all, 0.5), Percentile(all, 0.99)};
  };
  InProcess one, cores;
  const int core_count = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (baseline) {
    one = run_in_process(1);
    std::printf("in-process 1 thread: %.1f localizations/s, p50 %.2f ms, p99 %.2f ms\n",
                one.throughput, 1e3 * one.median, 1e3 * one.p99);
    // What the machine itself gives with every core busy: against it the
    // server's figure is the RPC path's cost alone (with the server on this
    // machine, as palletdockd's default of one worker per core).
    if (core_count > 1) {
      cores = run_in_process(core_count);
      std::printf("in-process %d threads: %.1f localizations/s (%.2fx 1 thread)\n", core_count,
                  cores.throughput, cores.throughput / one.throughput);
    }
  }
  const double baseline_throughput = one.throughput, baseline_median = one.median;

  std::vector<v1::LocalizeCall> calls;
  for (const LocalizeRequest& r : requests) {
    v1::LocalizeCall call;
    *call.mutable_request() = RequestToProto(r, "euro");
    calls.push_back(std::move(call));
  }
  client::PalletdockClient client(target, tls);
  if (!client.WaitForConnected(5.0)) {
    std::fprintf(stderr, "palletctl bench: cannot connect to %s\n", target.c_str());
    return kExitFailure;
  }
  std::vector<Stats> stats(concurrency);
  std::atomic<long> done{0};
  std::fprintf(stderr, "server, %d concurrent callers:\n", concurrency);
  const double elapsed =
      RunFor(concurrency, seconds, done, [&](int w, const std::atomic<bool>& stop) {
        for (size_t i = w; !stop; i += concurrency) {
          v1::LocalizeReply reply;
          const auto t0 = std::chrono::steady_clock::now();
          const grpc::Status status = client.Localize(calls[i % calls.size()], &reply);
          const double latency =
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          if (status.ok()) {
            stats[w].latencies.push_back(latency);
            ++done;
          } else {
            ++stats[w].errors[client::DescribeStatus(grpc::Status(status.error_code(), ""))];
          }
        }
      });
  Stats all;
  for (Stats& s : stats) {
    all.latencies.insert(all.latencies.end(), s.latencies.begin(), s.latencies.end());
    for (const auto& [code, n] : s.errors) all.errors[code] += n;
  }
  const double throughput = done / elapsed;
  std::printf("server %d callers: %.1f localizations/s", concurrency, throughput);
  if (baseline_throughput > 0.0)
    std::printf(" (%.2fx in-process 1 thread)", throughput / baseline_throughput);
  if (cores.throughput > 0.0)
    std::printf(" (%.2fx in-process %d threads)", throughput / cores.throughput, core_count);
  std::printf("\nlatency: p50 %.2f ms, p90 %.2f ms, p99 %.2f ms, max %.2f ms",
              1e3 * Percentile(all.latencies, 0.5), 1e3 * Percentile(all.latencies, 0.9),
              1e3 * Percentile(all.latencies, 0.99), 1e3 * Percentile(all.latencies, 1.0));
  if (baseline_median > 0.0)
    std::printf(" (p99 = %.2fx in-process p50)", Percentile(all.latencies, 0.99) / baseline_median);
  std::printf("\n");
  for (const auto& [code, n] : all.errors) std::printf("errors %s: %d\n", code.c_str(), n);
  return all.errors.empty() ? kExitOk : kExitFailure;
}

int BenchDock(const std::string& target, const client::TlsOptions& tls, int trucks,
              double seconds) {
  client::PalletdockClient client(target, tls);
  if (!client.WaitForConnected(5.0)) {
    std::fprintf(stderr, "palletctl bench: cannot connect to %s\n", target.c_str());
    return kExitFailure;
  }
  std::mutex mutex;
  std::vector<double> latencies;
  std::map<std::string, int> outcomes;
  long odometry_sent = 0, commands = 0, scans = 0;
  std::vector<double> lateral_errors;
  std::atomic<long> done{0};
  std::fprintf(stderr, "%d simulated trucks:\n", trucks);
  const auto start = std::chrono::steady_clock::now();
  RunFor(trucks, seconds, done, [&](int w, const std::atomic<bool>& stop) {
    for (int run = 0; !stop; ++run) {
      SimulatedTruckOptions options;
      options.truck_id = "bench-" + std::to_string(w);
      options.seed = static_cast<std::uint64_t>(1000 * w + run + 1);
      Rng rng(options.seed);
      options.pallet = {rng.Uniform(2.5, 3.5), rng.Uniform(-0.5, 0.5), rng.Uniform(-0.2, 0.2)};
      options.realtime = true;
      options.footprint_rays = 2;
      options.commands_counter = &done;
      const double left =
          seconds - std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (left < 1.0) break;
      options.max_time = left;
      const SimulatedTruckResult r = RunSimulatedTruck(client, options);
      std::lock_guard<std::mutex> lock(mutex);
      latencies.insert(latencies.end(), r.command_latencies.begin(), r.command_latencies.end());
      odometry_sent += r.odometry_sent;
      commands += r.commands_received;
      scans += r.scans_sent;
      const std::string outcome =
          !r.status.ok() ? client::DescribeStatus(grpc::Status(r.status.error_code(), ""))
          : r.final_state.empty() || r.final_state == "following" ||
                  r.final_state == "final_approach" || r.final_state == "localizing"
              ? "unfinished at the end of the run"
              : r.final_state;
      ++outcomes[outcome];
      if (r.final_state == "docked") lateral_errors.push_back(std::abs(r.lateral_error));
    }
  });
  std::printf(
      "%d trucks for %.0f s: %ld scans and %ld odometry updates sent, %ld commands "
      "received (%ld odometry updates unanswered)\n",
      trucks, seconds, scans, odometry_sent, commands, odometry_sent - commands);
  std::printf("command latency: p50 %.3f ms, p90 %.3f ms, p99 %.3f ms, max %.3f ms\n",
              1e3 * Percentile(latencies, 0.5), 1e3 * Percentile(latencies, 0.9),
              1e3 * Percentile(latencies, 0.99), 1e3 * Percentile(latencies, 1.0));
  for (const auto& [outcome, n] : outcomes) std::printf("dockings %s: %d\n", outcome.c_str(), n);
  if (!lateral_errors.empty())
    std::printf("docked: |lateral error| p50 %.4f m, max %.4f m\n", Percentile(lateral_errors, 0.5),
                Percentile(lateral_errors, 1.0));
  return odometry_sent == commands ? kExitOk : kExitFailure;
}

}  // namespace

int RunBench(const std::vector<std::string>& args) {
  CommandLine flags;
  if (const std::optional<int> done =
          ParseCommandLine("bench", args, {"server", "concurrency", "duration", "rpc", "scenes"},
                           {"no-baseline"}, kUsage, &flags))
    return *done;
  if (!flags.Has("server")) {
    std::fprintf(stderr, "palletctl bench: --server HOST:PORT is required\n\n%s", kUsage);
    return kExitBadInput;
  }
  const StatusOr<long long> concurrency = flags.Integer("concurrency", 2);
  const StatusOr<double> duration = flags.Double("duration", 10.0);
  const StatusOr<long long> scenes = flags.Integer("scenes", 16);
  if (!concurrency.ok() || *concurrency < 1 || *concurrency > 1000) {
    std::fprintf(stderr, "palletctl bench: --concurrency: must be in [1, 1000]\n");
    return kExitBadInput;
  }
  if (!duration.ok() || !(*duration > 0.0 && *duration <= 3600.0)) {
    std::fprintf(stderr, "palletctl bench: --duration: seconds in (0, 3600]\n");
    return kExitBadInput;
  }
  if (!scenes.ok() || *scenes < 1 || *scenes > 1000) {
    std::fprintf(stderr, "palletctl bench: --scenes: must be in [1, 1000]\n");
    return kExitBadInput;
  }
  const StatusOr<client::TlsOptions> tls = TlsFromFlags(flags);
  if (!tls.ok()) {
    std::fprintf(stderr, "palletctl bench: %s\n", tls.status().message().c_str());
    return kExitBadInput;
  }
  const std::string rpc = flags.Value("rpc").value_or("localize");
  if (rpc == "localize")
    return BenchLocalize(*flags.Value("server"), *tls, static_cast<int>(*concurrency), *duration,
                         static_cast<int>(*scenes), !flags.Has("no-baseline"));
  if (rpc == "dock")
    return BenchDock(*flags.Value("server"), *tls, static_cast<int>(*concurrency), *duration);
  std::fprintf(stderr, "palletctl bench: --rpc: localize or dock, not '%s'\n", rpc.c_str());
  return kExitBadInput;
}

}  // namespace palletdock::palletctl
