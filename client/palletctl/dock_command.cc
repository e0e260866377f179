// palletctl dock: a truck's live Dock stream against palletdockd, simulated
// or replayed from a recorded log.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "client/lib/palletdock_client.h"
#include "client/palletctl/command_line.h"
#include "client/palletctl/commands.h"
#include "client/palletctl/docking_plot.h"
#include "client/palletctl/simulated_truck.h"
#include "client/palletctl/tls_flags.h"
#include "core/geometry/angle.h"
#include "core/model/builtin_models.h"
#include "core/model/model_outline.h"
#include "proto/convert/json_io.h"
#include "proto/convert/model_adapter.h"

namespace palletdock::palletctl {
namespace {

CommandSpec DockSpec() {
  return {"dock",
          "usage: palletctl dock --server HOST:PORT --simulate [--vehicle forklift|diff]\n"
          "                      [--pallet x,y,theta] [--prior-error M,RAD] [--seed N]\n"
          "                      [--model NAME|FILE] [--truck ID] [--realtime] [--max-rate N]\n"
          "                      [--record LOG]\n"
          "                      [--camera-rate HZ] [--box x,y,theta,size_x,size_y]\n"
          "                      [--latency S] [--jitter S] [--loss P] [--plot FILE.png]\n"
          "       palletctl dock --server HOST:PORT --replay LOG\n"
          "\n"
          "Docks a truck through a live Dock stream. --simulate drives a simulated truck\n"
          "(the vehicle model and LIDAR simulator of palletdock's core) with the server's\n"
          "commands and prints the final docking error against the truth. --replay sends a\n"
          "recorded log (one JSON DockRequest per line, the first a start, as --record\n"
          "writes) and prints what the server answered.\n"
          "\n",
          {
              {"server", "HOST:PORT", "the palletdockd to dock with"},
              {"simulate", "", "run a simulated truck"},
              {"vehicle", "KIND", "forklift (tricycle) or diff (differential drive)", "forklift"},
              {"pallet", "x,y,theta", "true pallet pose in the truck's start frame, m, m, rad",
               "3,0.4,0.15"},
              {"model", "NAME|FILE",
               "the pallet: a built-in model, named in the start message, or a model file "
               "(palletctl model fit writes one), which the simulation draws and the start sends "
               "as model_definition",
               "euro"},
              {"prior-error", "M,RAD", "error of the prior the truck sends, m, rad", "0.1,0.05"},
              {"seed", "N", "seed of the vehicle's slip and the scan noise", "1"},
              {"truck", "ID", "truck id of the session", "sim-1"},
              {"realtime", "",
               "pace the truck to the wall clock (25 Hz scans, 50 Hz odometry); without it the "
               "truck's clock runs as fast as the server answers, within --max-rate"},
              {"max-rate", "N",
               "send at most N requests per second of wall time (500 is half the server's "
               "default rate_limits.stream_messages of 1000/s; about 6.7 times real time); 0: "
               "unpaced (raise the server's limit for that)",
               "500"},
              {"latency", "S",
               "emulate a network: each message is delayed S seconds one way on the truck's "
               "clock",
               "0"},
              {"jitter", "S", "... plus a uniform +-S seconds (at most the latency; in order)", "0"},
              {"loss", "P",
               "... and scans, images, odometry updates and commands are lost with probability P",
               "0"},
              {"camera-rate", "HZ",
               "also stream the simulated forklift camera's images (and its calibration) at HZ: "
               "the server then localizes with the vision filter (0: no camera)",
               "0"},
              {"box", "x,y,theta,sx,sy",
               "a box of sx by sy metres standing in the scene (pose m, m, rad)"},
              {"record", "LOG", "write every request sent to LOG, for --replay"},
              {"plot", "FILE.png",
               "draw the docking: the path the server planned, the true path driven and the "
               "server's estimate (m, the truck's start frame), the true pallet, the docking "
               "goal, and the lateral following error the server estimated (mm) over the path "
               "length (m)"},
              {"replay", "LOG", "replay a recorded log"},
          },
          "\nAngles are radians, or degrees with a deg suffix (--pallet 3,0.4,8.6deg).\n"
          "Before docking, the server must answer within 3 attempts of 1 s each.\n"
          "A broken stream is resumed (the server keeps the session for its resume grace);\n"
          "if the server no longer knows it (restarted), the docking starts over from\n"
          "localization. The truck stands while disconnected.\n"
          "\n"
          "Exit status: 0 when docked, 2 for bad input, 1 otherwise (aborted, stream failed).\n"};
}

double Percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const size_t i = std::min(values.size() - 1, static_cast<size_t>(p * values.size()));
  return values[i];
}

// Whether a palletdockd answers at the client's target; says so on stderr
// per attempt when not. Without this check a truck with no server behind
// --server waited in silence through the Dock stream's retries (51 s) before
// failing; a server that is up connects within milliseconds.
bool ServerReachable(client::PalletdockClient& client) {
  constexpr int kAttempts = 3;
  constexpr double kAttemptSeconds = 1.0;
  for (int attempt = 1; attempt <= kAttempts; ++attempt) {
    if (client.WaitForConnected(kAttemptSeconds)) return true;
    std::fprintf(stderr, "palletctl dock: no connection to %s (attempt %d of %d)%s\n",
                 client.target().c_str(), attempt, kAttempts,
                 attempt < kAttempts ? ", retrying" : "");
  }
  std::fprintf(stderr,
               "palletctl dock: cannot reach palletdockd at %s (--server) after %d attempts "
               "over %.0f s: is palletdockd running and listening on that address and port, "
               "with TLS on both sides or neither?\n",
               client.target().c_str(), kAttempts, kAttempts * kAttemptSeconds);
  return false;
}

StatusOr<double> OneNumber(const CommandLine& flags, const char* name) {
  const StatusOr<std::vector<double>> v = flags.Doubles(name, 1);
  if (!v.ok()) return v.status();
  return (*v)[0];
}

// The flags that shape the run besides the truck and the pallet.
Status ParsePacingAndScene(const CommandLine& flags, SimulatedTruckOptions* options) {
  options->realtime = flags.Has("realtime");
  options->max_message_rate = 500.0;
  for (auto [name, value] :
       {std::pair{"max-rate", &options->max_message_rate},
        std::pair{"latency", &options->network.latency},
        std::pair{"jitter", &options->network.jitter}, std::pair{"loss", &options->network.loss},
        std::pair{"camera-rate", &options->image_rate}}) {
    if (!flags.Has(name)) continue;
    const StatusOr<double> v = OneNumber(flags, name);
    if (!v.ok()) return v.status();
    *value = *v;
  }
  if (flags.Has("box")) {
    const StatusOr<std::vector<double>> b = flags.Doubles("box", 5, {2});
    if (!b.ok() || !((*b)[3] > 0.0 && (*b)[4] > 0.0))
      return Status::InvalidArgument("--box: x,y,theta,size_x,size_y with positive sizes");
    SceneBox box;
    box.pose = {(*b)[0], (*b)[1], (*b)[2]};
    box.size_x = (*b)[3];
    box.size_y = (*b)[4];
    options->boxes.push_back(box);
  }
  return Status::Ok();
}

StatusOr<SimulatedTruckOptions> ParseTruckOptions(const CommandLine& flags) {
  SimulatedTruckOptions options;
  if (flags.Has("truck")) options.truck_id = *flags.Value("truck");
  if (flags.Has("vehicle")) {
    const std::string kind = *flags.Value("vehicle");
    if (kind != "forklift" && kind != "diff")
      return Status::InvalidArgument("--vehicle: forklift or diff, not '" + kind + "'");
    options.vehicle = kind == "forklift" ? VehicleKind::kForklift : VehicleKind::kDifferentialDrive;
  }
  if (flags.Has("pallet")) {
    const StatusOr<std::vector<double>> p = flags.Doubles("pallet", 3, {2});
    if (!p.ok()) return p.status();
    options.pallet = {(*p)[0], (*p)[1], (*p)[2]};
  }
  if (flags.Has("model")) {
    const std::string name = *flags.Value("model");
    StatusOr<PalletModel> model = ResolveModel(name);
    if (!model.ok())
      return Status::InvalidArgument(
          "--model: " + model.status().message() +
          " (the simulated truck draws the pallet, so a server's site model needs its file here)");
    options.model = std::move(model).value();
  }
  if (flags.Has("prior-error")) {
    const StatusOr<std::vector<double>> e = flags.Doubles("prior-error", 2, {1});
    if (!e.ok()) return e.status();
    options.prior_position_error = (*e)[0];
    options.prior_heading_error = (*e)[1];
  }
  const StatusOr<long long> seed = flags.Integer("seed", 1);
  if (!seed.ok() || *seed < 0) return Status::InvalidArgument("--seed: must be an integer >= 0");
  options.seed = static_cast<std::uint64_t>(*seed);
  PALLETDOCK_RETURN_IF_ERROR(ParsePacingAndScene(flags, &options));
  if (std::string error; !options.IsValid(&error)) return Status::InvalidArgument(error);
  return options;
}

// What --plot draws, gathered from the server's answers as the truck reads
// them: the path it announced, the estimate and following error of each
// command on it.
class DockPlotRecorder {
 public:
  void Observe(const v1::DockResponse& r) {
    if (r.has_path()) {
      if (r.path_id() != path_id_) plot_.following_error.clear();
      path_id_ = r.path_id();
      plot_.planned.clear();
      for (const v1::PathSample& p : r.path().samples()) plot_.planned.emplace_back(p.x(), p.y());
      if (r.path().samples_size() > 0)
        plot_.path_length = r.path().samples(r.path().samples_size() - 1).s();
      const v1::Posture& g = r.path().goal();
      plot_.goal = Pose2d{g.x(), g.y(), g.theta()};
    } else if (r.has_command()) {
      const v1::DockCommand& c = r.command();
      plot_.estimated.emplace_back(c.estimate().x(), c.estimate().y());
      if (c.path_id() != 0 && c.path_id() == path_id_)
        plot_.following_error.emplace_back(plot_.path_length - c.remaining(), c.lateral_error());
    }
  }

  DockingPlot Finish(const SimulatedTruckOptions& options, const SimulatedTruckResult& r) {
    for (const Pose2d& p : r.trajectory) plot_.driven.push_back(p.Translation());
    if (options.model)
      plot_.pallet = ModelOutline(*options.model, options.pallet);
    else if (const StatusOr<PalletModel> model = BuiltinModel("euro"); model.ok())
      plot_.pallet = ModelOutline(*model, options.pallet);
    plot_.start = Eigen::Vector2d::Zero();
    plot_.frame = "truck's start frame = odometry frame";
    plot_.following_error_label = "lateral following error the server estimated";
    char title[256];
    std::snprintf(title, sizeof(title),
                  "truck %s via the server: %s; final error %+.1f mm along, %+.1f mm across, "
                  "%+.2f deg",
                  options.truck_id.c_str(),
                  r.final_state ? DockingStateName(*r.final_state) : "no end",
                  1e3 * r.longitudinal_error, 1e3 * r.lateral_error, RadToDeg(r.heading_error));
    plot_.title = title;
    return plot_;
  }

 private:
  DockingPlot plot_;
  std::uint64_t path_id_ = 0;
};

void PrintFitErrors(const SimulatedTruckResult& r) {
  // The fits against the simulated truth (x along the pallet's axis).
  double along = 0.0, across = 0.0, heading = 0.0;
  int n = 0;
  for (const SimulatedTruckResult::FitError& e : r.fit_errors) {
    if (e.initial) continue;
    along = std::max(along, std::abs(e.along));
    across = std::max(across, std::abs(e.across));
    heading = std::max(heading, std::abs(e.heading));
    ++n;
  }
  if (n > 0)
    std::printf(
        "re-localization error against the truth (%d fits): up to %.1f mm along the pallet, "
        "%.1f mm across, %.2f deg\n",
        n, 1e3 * along, 1e3 * across, RadToDeg(heading));
}

void PrintReport(const SimulatedTruckOptions& options, const SimulatedTruckResult& r) {
  std::printf("truck %s: %s after %.2f s%s%s\n", options.truck_id.c_str(),
              r.final_state ? DockingStateName(*r.final_state) : "no final state", r.duration,
              r.reason.empty() ? "" : ": ", r.reason.c_str());
  // Millimetres and degrees, as simulate-dock prints them.
  std::printf("final error: longitudinal %+.1f mm, lateral %+.1f mm, heading %+.3f deg\n",
              1e3 * r.longitudinal_error, 1e3 * r.lateral_error, RadToDeg(r.heading_error));
  std::printf(
      "messages: %d scans, %d odometry, %d commands; %d localizations (%d re-localizations "
      "applied)\n",
      r.scans_sent, r.odometry_sent, r.commands_received, r.localizations,
      r.relocalizations_applied);
  PrintFitErrors(r);
  if (r.images_sent > 0)
    std::printf("vision: %d images sent, up to %d laser points removed in one localization\n",
                r.images_sent, r.max_points_removed_by_vision);
  if (options.network.active())
    std::printf("emulated network: %.1f +- %.1f ms one way, %ld messages lost\n",
                1e3 * options.network.latency, 1e3 * options.network.jitter, r.network_lost);
  if (r.link_breaks > 0)
    std::printf("link: %d breaks, %d resumed, %d started over, %ld stale commands dropped\n",
                r.link_breaks, r.resumes, r.restarts, r.stale_commands_dropped);
  std::printf("command latency: p50 %.3f ms, p99 %.3f ms, max %.3f ms\n",
              1e3 * Percentile(r.command_latencies, 0.5),
              1e3 * Percentile(r.command_latencies, 0.99),
              1e3 * Percentile(r.command_latencies, 1.0));
}

// A file the run will write, opened now so that a bad name fails before the
// docking. Null (and said on stderr) when it cannot be written.
std::FILE* OpenOutput(const char* flag, const std::string& path) {
  std::FILE* file = std::fopen(path.c_str(), "w");
  if (file == nullptr)
    std::fprintf(stderr, "palletctl dock: --%s: cannot write %s\n", flag, path.c_str());
  return file;
}

int Simulate(const CommandLine& flags) {
  StatusOr<SimulatedTruckOptions> parsed = ParseTruckOptions(flags);
  if (!parsed.ok()) {
    std::fprintf(stderr, "palletctl dock: %s\n", parsed.status().message().c_str());
    return kExitBadInput;
  }
  SimulatedTruckOptions& options = *parsed;
  const std::optional<std::string> plot_file = flags.Value("plot");
  if (plot_file && !HasPngSuffix(*plot_file)) {
    std::fprintf(stderr, "palletctl dock: --plot: '%s' does not end in .png\n", plot_file->c_str());
    return kExitBadInput;
  }
  const StatusOr<client::TlsOptions> tls = TlsFromFlags(flags);
  if (!tls.ok()) {
    std::fprintf(stderr, "palletctl dock: %s\n", tls.status().message().c_str());
    return kExitBadInput;
  }
  std::FILE* record = nullptr;
  if (flags.Has("record") && (record = OpenOutput("record", *flags.Value("record"))) == nullptr)
    return kExitBadInput;
  if (plot_file) {
    std::FILE* probe = OpenOutput("plot", *plot_file);
    if (probe == nullptr) {
      if (record != nullptr) std::fclose(record);
      return kExitBadInput;
    }
    std::fclose(probe);
  }
  options.record = record;
  DockPlotRecorder recorder;
  if (plot_file) {
    options.keep_trajectory = true;
    options.observer = [&recorder](const v1::DockResponse& r) { recorder.Observe(r); };
  }
  client::PalletdockClient client(*flags.Value("server"), *tls);
  const bool reachable = ServerReachable(client);
  const SimulatedTruckResult r =
      reachable ? RunSimulatedTruck(client, options) : SimulatedTruckResult{};
  if (record != nullptr) std::fclose(record);
  if (!reachable) return kExitFailure;
  if (!r.status.ok()) {
    std::fprintf(stderr, "palletctl dock: %s\n", client::DescribeStatus(r.status).c_str());
    return r.status.error_code() == grpc::StatusCode::INVALID_ARGUMENT ? kExitBadInput
                                                                       : kExitFailure;
  }
  PrintReport(options, r);
  int status = r.docked() ? kExitOk : kExitFailure;
  if (plot_file) {
    if (Status s = WriteDockingPlot(*plot_file, recorder.Finish(options, r)); !s.ok()) {
      std::fprintf(stderr, "palletctl dock: --plot: %s\n", s.message().c_str());
      status = kExitFailure;
    }
  }
  return status;
}

// "final approach" for DOCK_STATE_FINAL_APPROACH: the words the simulated
// truck's report uses.
std::string PlainStateName(v1::DockState state) {
  std::string name = v1::DockState_Name(state);
  if (name.rfind("DOCK_STATE_", 0) == 0) name = name.substr(11);
  for (char& c : name) c = c == '_' ? ' ' : static_cast<char>(std::tolower(c));
  return name;
}

int Replay(const CommandLine& flags) {
  const std::string path = *flags.Value("replay");
  std::ifstream in(path);
  if (!in) {
    std::fprintf(stderr, "palletctl dock: %s: cannot read\n", path.c_str());
    return kExitBadInput;
  }
  std::vector<v1::DockRequest> requests;
  int line_number = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_number;
    if (line.empty()) continue;
    v1::DockRequest request;
    if (Status s = JsonToMessage(line, &request); !s.ok()) {
      std::fprintf(stderr, "palletctl dock: %s:%d: %s\n", path.c_str(), line_number,
                   s.message().c_str());
      return kExitBadInput;
    }
    requests.push_back(std::move(request));
  }
  if (requests.empty() || !requests.front().has_start()) {
    std::fprintf(stderr, "palletctl dock: %s: the first request must be a start\n", path.c_str());
    return kExitBadInput;
  }
  const StatusOr<client::TlsOptions> tls = TlsFromFlags(flags);
  if (!tls.ok()) {
    std::fprintf(stderr, "palletctl dock: %s\n", tls.status().message().c_str());
    return kExitBadInput;
  }
  client::PalletdockClient client(*flags.Value("server"), *tls);
  if (!ServerReachable(client)) return kExitFailure;
  std::unique_ptr<client::DockStream> stream;
  v1::DockResponse response;
  grpc::Status status =
      client.OpenDock(requests.front().start(), client::BackoffOptions{}, &stream, &response);
  if (!status.ok()) {
    std::fprintf(stderr, "palletctl dock: %s\n", client::DescribeStatus(status).c_str());
    return kExitFailure;
  }
  std::string state = "localizing";
  int commands = 0;
  auto print = [&](const v1::DockResponse& r) {
    if (r.has_state()) {
      state = PlainStateName(r.state().state());
      std::printf("state %s%s%s\n", state.c_str(), r.state().reason().empty() ? "" : ": ",
                  r.state().reason().c_str());
    } else if (r.has_localization()) {
      const v1::DockLocalization& l = r.localization();
      std::printf("localization (%s) %s%s\n", l.initial() ? "initial" : "re-localization",
                  l.result().accepted() ? "accepted" : "not accepted",
                  l.applied() ? ", applied" : "");
    } else if (r.has_path()) {
      std::printf("path with %d segments\n", r.path().segments_size());
    } else if (r.has_command()) {
      ++commands;
    }
  };
  print(response);
  bool ended = false;
  for (size_t i = 1; i < requests.size() && !ended; ++i) {
    if (!stream->Send(requests[i])) break;
    if (!requests[i].has_odometry()) continue;
    const std::uint64_t sequence = requests[i].odometry().sequence();
    for (;;) {
      if (!stream->Read(&response)) {
        ended = true;
        break;
      }
      print(response);
      if (response.has_command() && response.command().sequence() == sequence) break;
    }
  }
  stream->CloseSend();
  status = stream->Finish();
  std::printf("%d commands; stream ended: %s\n", commands, client::DescribeStatus(status).c_str());
  return state == "docked" ? kExitOk : kExitFailure;
}

}  // namespace

int RunDock(const std::vector<std::string>& args) {
  CommandLine flags;
  const CommandSpec spec = DockSpec();
  if (const std::optional<int> done = ParseCommandLine(spec, args, &flags)) return *done;
  if (!flags.Has("server") || flags.Has("simulate") == flags.Has("replay")) {
    std::fprintf(
        stderr,
        "palletctl dock: give --server and one of --simulate, --replay (see palletctl %s --help)\n",
        spec.name);
    return kExitBadInput;
  }
  if (flags.Has("replay") && flags.Has("plot")) {
    std::fprintf(stderr, "palletctl dock: --plot: only with --simulate (a replay has no truth)\n");
    return kExitBadInput;
  }
  return flags.Has("simulate") ? Simulate(flags) : Replay(flags);
}

}  // namespace palletdock::palletctl
