// palletctl bench: a load generator for palletdockd.
#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "client/lib/metrics_scrape.h"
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
#include "proto/convert/localize_adapter.h"

namespace palletdock::palletctl {
namespace {

// Defaults of the flags.
constexpr int kDefaultConcurrency = 2;
constexpr double kDefaultDuration = 10.0;  // s
constexpr int kDefaultScenes = 16;
constexpr int kDefaultRounds = 3;

// The command line of `palletctl bench`: its flags, their help and defaults.
CommandSpec BenchSpec() {
  return {
      "bench",
      "usage: palletctl bench --server HOST:PORT --concurrency N --duration S\n"
      "                       [--rpc localize|dock] [--scenes K] [--no-baseline]\n"
      "                       [--rounds R] [--metrics HOST:PORT]\n"
      "\n"
      "Loads a palletdockd server and prints throughput and latency percentiles, with a\n"
      "progress line on stderr while it runs.\n"
      "\n"
      "--rpc localize: N callers, each on its own connection (all driven by one thread),\n"
      "send Localize back to back for S seconds, cycling over K seeded simulated scenes\n"
      "(10 scans of a SICK S3000 each, with a prior). Unless --no-baseline, the same\n"
      "requests also run in this process on one thread and on one thread per core, and\n"
      "the server's figures are compared with both (against all cores: the RPC path's\n"
      "cost, when the server runs on this machine). The three take turns in R rounds of\n"
      "S/R seconds each, so a shared machine's drifting speed falls on all of them alike.\n"
      "--rpc dock: N simulated trucks each dock in real time (25 Hz scans, 50 Hz\n"
      "odometry) again and again for S seconds; prints command latency (odometry sent to\n"
      "command received), messages sent and answered, and docking outcomes.\n"
      "\n",
      {
          {"server", "HOST:PORT", "the palletdockd server to load (required)"},
          {"concurrency", "N", "callers (localize) or trucks (dock), a count in [1, 1000]",
           std::to_string(kDefaultConcurrency)},
          {"duration", "S",
           "seconds of load on the server, in (0, 3600]; localize with its baselines takes about "
           "3 S in all (said when it starts)",
           cli::FormatNumber(kDefaultDuration)},
          {"rpc", "KIND", "what to load: localize or dock", "localize"},
          {"scenes", "K", "localize: simulated scenes cycled over, a count in [1, 1000]",
           std::to_string(kDefaultScenes)},
          {"no-baseline", "", "localize: skip the in-process comparison runs"},
          {"rounds", "R", "localize: turns of server and baselines, a count in [1, 100]",
           std::to_string(kDefaultRounds)},
          {"metrics", "HOST:PORT",
           "localize: the server's /metrics address: also prints the server's CPU time per "
           "call (ms) against the in-process CPU time per localization, the RPC path's own "
           "cost without the load generator's"},
      }};
}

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
// progress from `done` once a second under `label`.
template <typename Body>
double RunFor(const std::string& label, int workers, double seconds, const std::atomic<long>& done,
              Body body) {
  std::atomic<bool> stop{false};
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::thread> threads;
  for (int w = 0; w < workers; ++w) threads.emplace_back([&, w] { body(w, stop); });
  for (;;) {
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::fprintf(stderr, "\r%s [%5.1f / %.1f s] %ld done, %.1f /s   ", label.c_str(), elapsed,
                 seconds, done.load(), done.load() / elapsed);
    if (elapsed >= seconds) break;
  }
  stop = true;
  for (std::thread& t : threads) t.join();
  std::fprintf(stderr, "\n");
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// The CPU time this thread has used, in seconds.
double ThreadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec + t.tv_nsec * 1e-9;
}

// The CPU time this whole process has used, in seconds.
double ProcessCpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_utime.tv_sec + usage.ru_utime.tv_usec * 1e-6 + usage.ru_stime.tv_sec +
         usage.ru_stime.tv_usec * 1e-6;
}

// One phase of the localize bench (in-process on K threads, or the server),
// summed over its rounds.
struct Phase {
  long done = 0;
  double seconds = 0.0;
  double cpu_seconds = 0.0;      // of the threads that localized, or of the server process
  long cpu_calls = 0;            // the calls cpu_seconds covers
  double own_cpu_seconds = 0.0;  // of this process (the load generator), server phase
  Stats stats;
  double throughput() const { return seconds > 0.0 ? done / seconds : 0.0; }
  double cpu_per_call() const { return cpu_calls > 0 ? cpu_seconds / cpu_calls : 0.0; }
};

// The server's CPU seconds and finished Localize calls, from its /metrics.
bool ServerCounters(const std::string& metrics, double* cpu_seconds, double* calls,
                    std::string* error) {
  std::string text;
  if (!client::ScrapeMetrics(metrics, &text, error)) return false;
  if (text.find("process_cpu_seconds_total") == std::string::npos) {
    *error = "metrics: " + metrics + " has no process_cpu_seconds_total (not palletdockd?)";
    return false;
  }
  *cpu_seconds = client::MetricSum(text, "process_cpu_seconds_total");
  *calls = client::MetricSum(text, "palletdock_requests_total", {"rpc=\"Localize\""});
  return true;
}

// The server's CPU counters at the last look, to charge each server phase
// with the difference (with --metrics only).
struct ServerCpuMarks {
  std::optional<std::string> metrics;
  double cpu_seconds = 0.0;
  double calls = 0.0;
  std::string error;  // of the last scrape that failed
};

// The same requests localized in this process on `threads` threads, one
// Localizer each, for `slice` seconds.
void LocalizeInProcess(const std::vector<LocalizeRequest>& requests, const PalletModel& model,
                       int threads, double slice, const std::string& label, Phase* phase) {
  std::vector<std::vector<double>> latencies(threads);
  std::vector<double> cpu(threads, 0.0);
  std::atomic<long> done{0};
  phase->seconds += RunFor(label, threads, slice, done, [&](int w, const std::atomic<bool>& stop) {
    const Localizer localizer{LocalizerOptions{}};
    const double cpu_start = ThreadCpuSeconds();
    for (size_t i = w; !stop; i += threads) {
      const auto t0 = std::chrono::steady_clock::now();
      (void)localizer.Localize(requests[i % requests.size()], model);
      latencies[w].push_back(
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      ++done;
    }
    cpu[w] = ThreadCpuSeconds() - cpu_start;
  });
  phase->done += done;
  phase->cpu_calls += done;
  for (int w = 0; w < threads; ++w) {
    phase->cpu_seconds += cpu[w];
    phase->stats.latencies.insert(phase->stats.latencies.end(), latencies[w].begin(),
                                  latencies[w].end());
  }
}

// Keeps one Localize call in flight per client on `queue` until `stop`,
// recording each caller's latencies and errors.
void DriveLocalizeCalls(const std::vector<std::unique_ptr<client::PalletdockClient>>& clients,
                        const std::vector<v1::LocalizeCall>& calls, const std::atomic<bool>& stop,
                        std::vector<Stats>* stats, std::atomic<long>* done) {
  struct InFlight {
    std::unique_ptr<grpc::ClientContext> context;
    v1::LocalizeReply reply;
    grpc::Status status;
    std::unique_ptr<grpc::ClientAsyncResponseReader<v1::LocalizeReply>> reader;
    std::chrono::steady_clock::time_point sent;
    size_t next = 0;  // request index
  };
  const int concurrency = static_cast<int>(clients.size());
  grpc::CompletionQueue queue;
  std::vector<InFlight> calls_in_flight(static_cast<size_t>(concurrency));
  auto send = [&](int w) {
    InFlight& c = calls_in_flight[static_cast<size_t>(w)];
    c.context = std::make_unique<grpc::ClientContext>();
    c.context->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
    c.reply.Clear();
    c.sent = std::chrono::steady_clock::now();
    c.reader = clients[static_cast<size_t>(w)]->StartLocalize(
        c.context.get(), calls[c.next % calls.size()], &c.reply, &c.status, &queue,
        reinterpret_cast<void*>(static_cast<intptr_t>(w)));
    c.next += static_cast<size_t>(concurrency);
  };
  for (int w = 0; w < concurrency; ++w) {
    calls_in_flight[static_cast<size_t>(w)].next = static_cast<size_t>(w);
    send(w);
  }
  int running = concurrency;
  void* tag = nullptr;
  bool ok = false;
  while (running > 0 && queue.Next(&tag, &ok)) {
    const int w = static_cast<int>(reinterpret_cast<intptr_t>(tag));
    InFlight& c = calls_in_flight[static_cast<size_t>(w)];
    const double latency =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - c.sent).count();
    if (c.status.ok()) {
      (*stats)[w].latencies.push_back(latency);
      ++*done;
    } else {
      ++(*stats)[w].errors[client::DescribeStatus(grpc::Status(c.status.error_code(), ""))];
    }
    if (stop)
      --running;
    else
      send(w);
  }
  queue.Shutdown();
  while (queue.Next(&tag, &ok)) {
  }
}

// All callers' calls from one thread on one completion queue, for `slice`
// seconds. One thread because every thread of a process that waits on a
// gRPC queue is one of its pollers, and pollers take turns reading every
// connection: with a thread per caller, one often read another's answer and
// woke it (measured on this 2-core VM: 2 futex calls per call, and the load
// generator's CPU taken from the server it loads).
void LocalizeThroughServer(const std::vector<std::unique_ptr<client::PalletdockClient>>& clients,
                           const std::vector<v1::LocalizeCall>& calls, double slice,
                           const std::string& label, ServerCpuMarks* marks, Phase* phase) {
  std::vector<Stats> stats(clients.size());
  std::atomic<long> done{0};
  const double own_cpu_start = ProcessCpuSeconds();
  phase->seconds += RunFor(label, 1, slice, done, [&](int, const std::atomic<bool>& stop) {
    DriveLocalizeCalls(clients, calls, stop, &stats, &done);
  });
  phase->own_cpu_seconds += ProcessCpuSeconds() - own_cpu_start;
  phase->done += done;
  for (Stats& st : stats) {
    phase->stats.latencies.insert(phase->stats.latencies.end(), st.latencies.begin(),
                                  st.latencies.end());
    for (const auto& [code, n] : st.errors) phase->stats.errors[code] += n;
  }
  double cpu = 0.0, finished = 0.0;
  if (marks->metrics && ServerCounters(*marks->metrics, &cpu, &finished, &marks->error)) {
    phase->cpu_seconds += cpu - marks->cpu_seconds;
    phase->cpu_calls += std::lround(finished - marks->calls);
    marks->cpu_seconds = cpu;
    marks->calls = finished;
  }
}

// The localize bench's figures: the in-process baselines (`one` thread,
// all `core_count` cores), the server's throughput against them, its
// latency percentiles and, with --metrics, its CPU per call.
void PrintLocalizeBench(Phase& one, const Phase& cores, Phase& server, int core_count,
                        int concurrency, bool baseline, const ServerCpuMarks& marks) {
  const double baseline_median = Percentile(one.stats.latencies, 0.5);
  if (baseline) {
    std::printf(
        "in-process 1 thread: %.1f localizations/s, p50 %.2f ms, p99 %.2f ms, CPU %.2f ms "
        "per localization\n",
        one.throughput(), 1e3 * baseline_median, 1e3 * Percentile(one.stats.latencies, 0.99),
        1e3 * one.cpu_per_call());
    if (core_count > 1)
      std::printf("in-process %d threads: %.1f localizations/s (%.2fx 1 thread)\n", core_count,
                  cores.throughput(), cores.throughput() / one.throughput());
  }
  std::printf("server %d callers: %.1f localizations/s", concurrency, server.throughput());
  if (baseline) {
    std::printf(" (%.2fx in-process 1 thread)", server.throughput() / one.throughput());
    if (core_count > 1)
      std::printf(" (%.2fx in-process %d threads)", server.throughput() / cores.throughput(),
                  core_count);
  }
  std::vector<double>& latencies = server.stats.latencies;
  std::printf("\nlatency: p50 %.2f ms, p90 %.2f ms, p99 %.2f ms, max %.2f ms",
              1e3 * Percentile(latencies, 0.5), 1e3 * Percentile(latencies, 0.9),
              1e3 * Percentile(latencies, 0.99), 1e3 * Percentile(latencies, 1.0));
  if (baseline && baseline_median > 0.0)
    std::printf(" (p99 = %.2fx in-process p50)", Percentile(latencies, 0.99) / baseline_median);
  std::printf("\n");
  if (marks.metrics && server.cpu_calls > 0) {
    // The server's own cost beside the localization, without the load
    // generator's share of a machine both run on.
    std::printf("server CPU: %.2f ms per call", 1e3 * server.cpu_per_call());
    if (baseline && one.cpu_per_call() > 0.0)
      std::printf(" (in-process %.2f ms: the RPC path adds %.0f %%)", 1e3 * one.cpu_per_call(),
                  100.0 * (server.cpu_per_call() / one.cpu_per_call() - 1.0));
    std::printf("\n");
    // The rest of the machine's time: the load generator, and idle cores.
    if (server.done > 0)
      std::printf("load generator CPU: %.2f ms per call\n",
                  1e3 * server.own_cpu_seconds / server.done);
  } else if (marks.metrics) {
    std::fprintf(stderr, "palletctl bench: --%s\n", marks.error.c_str());
  }
  for (const auto& [code, n] : server.stats.errors) std::printf("errors %s: %d\n", code.c_str(), n);
}

// --duration is each phase's time: says what the whole run takes.
void SayHowLongTheRunTakes(double seconds, bool baseline, int rounds) {
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int phases = baseline ? (cores > 1 ? 3 : 2) : 1;
  if (phases == 1) return;
  std::fprintf(stderr,
               "palletctl bench: %g s against the server, and as long for each in-process "
               "baseline (1 thread%s), in %d rounds: about %g s in all (--no-baseline: "
               "%g s)\n",
               seconds, cores > 1 ? (", " + std::to_string(cores) + " threads").c_str() : "",
               rounds, phases * seconds, seconds);
}

int BenchLocalize(const std::string& target, const client::TlsOptions& tls, int concurrency,
                  double seconds, int scenes, bool baseline, int rounds,
                  const std::optional<std::string>& metrics) {
  SayHowLongTheRunTakes(seconds, baseline, rounds);
  const std::vector<LocalizeRequest> requests = Scenes(scenes);
  const PalletModel euro = *BuiltinModel("euro");
  std::vector<v1::LocalizeCall> calls;
  for (const LocalizeRequest& r : requests) {
    v1::LocalizeCall call;
    *call.mutable_request() = RequestToProto(r, "euro");
    calls.push_back(std::move(call));
  }
  // Each caller on its own connection, as separate trucks and WMS hosts are.
  std::vector<std::unique_ptr<client::PalletdockClient>> clients;
  for (int w = 0; w < concurrency; ++w) {
    clients.push_back(
        std::make_unique<client::PalletdockClient>(target, tls, client::Connection::kOwn));
    if (!clients.back()->WaitForConnected(5.0)) {
      std::fprintf(stderr, "palletctl bench: cannot connect to %s\n", target.c_str());
      return kExitFailure;
    }
  }
  ServerCpuMarks marks;
  marks.metrics = metrics;
  if (metrics && !ServerCounters(*metrics, &marks.cpu_seconds, &marks.calls, &marks.error)) {
    std::fprintf(stderr, "palletctl bench: --%s\n", marks.error.c_str());
    return kExitFailure;
  }

  // The phases take turns, `rounds` times, so that the slow drifts of a
  // shared machine's speed (seen here: one thread's figure moving 30 %
  // between runs a minute apart) fall on all of them alike.
  const int core_count = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  Phase one, cores, server;
  for (int round = 1; round <= rounds; ++round) {
    const std::string of =
        rounds > 1 ? " (round " + std::to_string(round) + "/" + std::to_string(rounds) + ")" : "";
    if (baseline) {
      LocalizeInProcess(requests, euro, 1, seconds / rounds, "in-process, 1 thread" + of, &one);
      // What the machine itself gives with every core busy: against it the
      // server's figure is the RPC path's cost alone (with the server on this
      // machine, as palletdockd's default of one worker per core).
      if (core_count > 1)
        LocalizeInProcess(requests, euro, core_count, seconds / rounds,
                          "in-process, " + std::to_string(core_count) + " threads" + of, &cores);
    }
    LocalizeThroughServer(clients, calls, seconds / rounds,
                          "server, " + std::to_string(concurrency) + " callers" + of, &marks,
                          &server);
  }
  PrintLocalizeBench(one, cores, server, core_count, concurrency, baseline, marks);
  return server.stats.errors.empty() ? kExitOk : kExitFailure;
}

int BenchDock(const std::string& target, const client::TlsOptions& tls, int trucks,
              double seconds) {
  // Each truck on its own connection, as real trucks are: on one shared
  // connection the server's per-connection cap on Dock sessions
  // (limits.max_streams_per_connection) refuses all but the first trucks.
  std::vector<std::unique_ptr<client::PalletdockClient>> clients;
  for (int w = 0; w < trucks; ++w) {
    clients.push_back(
        std::make_unique<client::PalletdockClient>(target, tls, client::Connection::kOwn));
    if (!clients.back()->WaitForConnected(5.0)) {
      std::fprintf(stderr, "palletctl bench: cannot connect to %s\n", target.c_str());
      return kExitFailure;
    }
  }
  std::mutex mutex;
  std::vector<double> latencies;
  std::map<std::string, int> outcomes;
  long odometry_sent = 0, commands = 0, scans = 0;
  std::vector<double> lateral_errors, heading_errors, longitudinal_errors, fixes_applied;
  std::atomic<long> done{0};
  std::fprintf(stderr, "%d simulated trucks:\n", trucks);
  const auto start = std::chrono::steady_clock::now();
  RunFor("trucks", trucks, seconds, done, [&](int w, const std::atomic<bool>& stop) {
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
      const SimulatedTruckResult r = RunSimulatedTruck(*clients[static_cast<size_t>(w)], options);
      std::lock_guard<std::mutex> lock(mutex);
      latencies.insert(latencies.end(), r.command_latencies.begin(), r.command_latencies.end());
      odometry_sent += r.odometry_sent;
      commands += r.commands_received;
      scans += r.scans_sent;
      const std::string outcome =
          !r.status.ok() ? client::DescribeStatus(grpc::Status(r.status.error_code(), ""))
          : !r.final_state || !IsFinal(*r.final_state) ? "unfinished at the end of the run"
                                                       : r.final_state_name();
      ++outcomes[outcome];
      if (r.docked()) {
        lateral_errors.push_back(std::abs(r.lateral_error));
        heading_errors.push_back(std::abs(r.heading_error));
        longitudinal_errors.push_back(std::abs(r.longitudinal_error));
        fixes_applied.push_back(r.relocalizations_applied);
      }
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
  if (!lateral_errors.empty()) {
    std::printf("docked: |lateral error| p50 %.4f m, max %.4f m\n", Percentile(lateral_errors, 0.5),
                Percentile(lateral_errors, 1.0));
    std::printf(
        "docked: |heading error| p50 %.3f deg, max %.3f deg; |longitudinal error| p50 %.4f m, "
        "max %.4f m\n",
        Percentile(heading_errors, 0.5) * 180.0 / M_PI,
        Percentile(heading_errors, 1.0) * 180.0 / M_PI, Percentile(longitudinal_errors, 0.5),
        Percentile(longitudinal_errors, 1.0));
    std::printf("docked: re-localizations applied per docking p10 %.0f, p50 %.0f\n",
                Percentile(fixes_applied, 0.1), Percentile(fixes_applied, 0.5));
    // The docking bars of docs/accuracy.md: 10 mm longitudinal, 5 mm
    // lateral, 0.3 deg heading.
    int outside = 0;
    for (size_t i = 0; i < lateral_errors.size(); ++i)
      outside += longitudinal_errors[i] > 0.010 || lateral_errors[i] > 0.005 ||
                 heading_errors[i] > 0.3 * M_PI / 180.0;
    std::printf("docked: %d of %zu outside the docking bars (10 mm / 5 mm / 0.3 deg)\n", outside,
                lateral_errors.size());
  }
  return odometry_sent == commands ? kExitOk : kExitFailure;
}

}  // namespace

int RunBench(const std::vector<std::string>& args) {
  CommandLine flags;
  const CommandSpec spec = BenchSpec();
  if (const std::optional<int> done = ParseCommandLine(spec, args, &flags)) return *done;
  if (!flags.Has("server")) {
    std::fprintf(stderr,
                 "palletctl bench: --server HOST:PORT is required (see palletctl %s --help)\n",
                 spec.name);
    return kExitBadInput;
  }
  const StatusOr<long long> concurrency = flags.Integer("concurrency", kDefaultConcurrency);
  const StatusOr<double> duration = flags.Double("duration", kDefaultDuration);
  const StatusOr<long long> scenes = flags.Integer("scenes", kDefaultScenes);
  const StatusOr<long long> rounds = flags.Integer("rounds", kDefaultRounds);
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
  if (!rounds.ok() || *rounds < 1 || *rounds > 100) {
    std::fprintf(stderr, "palletctl bench: --rounds: must be in [1, 100]\n");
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
                         static_cast<int>(*scenes), !flags.Has("no-baseline"),
                         flags.Has("no-baseline") ? 1 : static_cast<int>(*rounds),
                         flags.Value("metrics"));
  if (rpc == "dock")
    return BenchDock(*flags.Value("server"), *tls, static_cast<int>(*concurrency), *duration);
  std::fprintf(stderr, "palletctl bench: --rpc: localize or dock, not '%s'\n", rpc.c_str());
  return kExitBadInput;
}

}  // namespace palletdock::palletctl
