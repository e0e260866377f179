// palletctl simulate-dock: closed-loop PC-Sliding docking in simulation, with
// a plot like the paper's Fig. 11 (planned and driven paths) and Fig. 12
// (following error over path length).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "client/palletctl/command_line.h"
#include "client/palletctl/commands.h"
#include "client/palletctl/docking_plot.h"
#include "core/geometry/angle.h"
#include "core/model/builtin_models.h"
#include "core/model/model_outline.h"
#include "core/sim/docking_simulation.h"
#include "proto/convert/json_io.h"
#include "proto/convert/sim/docking_summary_adapter.h"
#include "proto/convert/path_adapter.h"

namespace palletdock::palletctl {
namespace {

CommandSpec SimulateDockSpec() {
  return {"simulate-dock",
          "usage: palletctl simulate-dock --local (--pallet x,y,theta | --goal x,y,theta,kappa)\n"
          "                               [--start x,y,theta,kappa] [--vehicle forklift|diff]\n"
          "                               [--slip 0.02] [--odometry-noise 0.01] [--seed N]\n"
          "                               [--localization-period S] [--localizer noise|lidar]\n"
          "                               [--json]\n"
          "                               [--plot FILE.png] [--trajectory FILE.csv]\n"
          "\n"
          "Docks a simulated vehicle to the pallet through the server's docking session\n"
          "(first fit, plan, PC-Sliding on odometry corrected by re-localizations), or\n"
          "follows a path to a goal posture with the PC-Sliding controller alone; prints\n"
          "the true final longitudinal, lateral and heading errors and the largest\n"
          "following error.\n"
          "Metres, 1/m; angles in radians, or degrees with a deg suffix (0.15 or 8.6deg).\n"
          "Through a server: palletctl dock --server HOST:PORT --simulate.\n"
          "\n",
          {
              {"local", "", "simulate in this process"},
              {"pallet", "x,y,theta", "pallet pose (docs/formats.md's pallet frame), m, m, rad"},
              {"goal", "x,y,theta,kappa",
               "follow a path to this posture instead (e.g. Fig. 11), m, m, rad, 1/m"},
              {"start", "x,y,theta,kappa", "true start posture, m, m, rad, 1/m", "0,0,0,0"},
              {"vehicle", "NAME", "forklift (tricycle) or diff (1.1 m mockup)", "forklift"},
              {"slip", "S", "mean wheel slip ratio", "0.02"},
              {"odometry-noise", "N", "relative encoder noise per reading", "0.01"},
              {"localization-period", "S",
               "seconds between re-localizations while driving (0: the first fit only, then "
               "odometry); default the server's docking.relocalize_period, 0.5, and "
               "docking.near_relocalize_period, 0.1, over the last docking.near_distance"},
              {"localizer", "NAME",
               "noise (the truth plus the paper's fit noise) or lidar (simulated scans through "
               "the real localizer)",
               "noise"},
              {"seed", "N", "seed of the disturbances", "1"},
              {"json", "", "print the run as one line of JSON"},
              {"plot", "FILE.png",
               "planned and driven paths (m), pallet, docking goal, and the true lateral "
               "following error (mm) over the path"},
              {"trajectory", "FILE.csv", "one row per control cycle"},
          },
          "\nExit status: 0 when the vehicle docked, 1 when it aborted (the reason is\n"
          "printed) or a file could not be written, 2 for bad input.\n"};
}

StatusOr<Posture> PostureFlag(const CommandLine& flags, const std::string& name) {
  const StatusOr<std::vector<double>> v = flags.Doubles(name, 4, {2});
  if (!v.ok()) return v.status();
  return Posture{(*v)[0], (*v)[1], (*v)[2], (*v)[3]};
}

bool WriteTrajectory(const std::string& file, const DockingSimulationResult& r) {
  std::ofstream out(file);
  if (!out) return false;
  out << "time,s,true_x,true_y,true_theta,true_kappa,estimate_x,estimate_y,estimate_theta,"
         "lateral_error,heading_error,estimated_lateral_error,speed_command,curvature_command,"
         "state\n";
  char line[512];
  for (const DockingTrace& t : r.trace) {
    std::snprintf(line, sizeof(line),
                  "%.3f,%.5f,%.5f,%.5f,%.6f,%.5f,%.5f,%.5f,%.6f,%.6f,%.6f,%.6f,%.4f,%.5f,%s\n",
                  t.time, t.s, t.truth.x, t.truth.y, t.truth.theta, t.truth.kappa, t.estimate.x,
                  t.estimate.y, t.estimate.theta, t.true_lateral_error, t.true_heading_error,
                  t.estimated_lateral_error, t.speed_command, t.curvature_command,
                  DockingStateName(t.state));
    out << line;
  }
  return static_cast<bool>(out);
}

// What --plot draws: Fig. 11 (map) above Fig. 12 (true lateral following
// error over the planned path's arc length).
DockingPlot PlotOf(const DockingSimulationResult& r, const std::optional<Pose2d>& pallet,
                   const std::string& title) {
  DockingPlot plot;
  plot.title = title;
  plot.frame = "world frame";
  for (const PathSample& p : r.plan.Sample(0.01))
    plot.planned.emplace_back(p.posture.x, p.posture.y);
  for (const DockingTrace& t : r.trace) {
    plot.driven.emplace_back(t.truth.x, t.truth.y);
    plot.following_error.emplace_back(t.s, t.true_lateral_error);
  }
  if (pallet) {
    if (const StatusOr<PalletModel> model = BuiltinModel(kDefaultModelName); model.ok())
      plot.pallet = ModelOutline(*model, *pallet);
  }
  plot.start = Eigen::Vector2d(r.plan.start().x, r.plan.start().y);
  plot.goal = r.goal.pose();
  plot.following_error_label = "true lateral following error";
  plot.path_length = r.plan.Length();
  return plot;
}

// What the flags ask for.
struct SimulateDockRun {
  DockingSimulationOptions options;
  std::string vehicle;
  Posture start;
  std::optional<Pose2d> pallet;  // else goal
  Posture goal;
};

Status ParseVehicleAndDisturbances(const CommandLine& flags, SimulateDockRun* run) {
  DockingSimulationOptions& options = run->options;
  run->vehicle = flags.Value("vehicle").value_or("forklift");
  if (run->vehicle == "forklift") {
    options.vehicle = VehicleKind::kForklift;
  } else if (run->vehicle == "diff") {
    options.vehicle = VehicleKind::kDifferentialDrive;
  } else {
    return Status::InvalidArgument("--vehicle: '" + run->vehicle + "' is not forklift or diff");
  }
  for (auto [flag, target] : {std::pair{"slip", &options.disturbance.slip},
                              std::pair{"odometry-noise", &options.disturbance.odometry_noise}}) {
    const StatusOr<double> v = flags.Double(flag, *target);
    if (!v.ok()) return v.status();
    // The flags' own ranges (VehicleDisturbanceOptions'), named by flag.
    if (!(std::isfinite(*v) && *v >= 0.0 && *v < 0.5))
      return Status::InvalidArgument(std::string("--") + flag + ": must be in [0, 0.5)");
    *target = *v;
  }
  if (flags.Has("localization-period")) {
    const StatusOr<double> period = flags.Double("localization-period", 0.0);
    if (!period.ok()) return period.status();
    if (!(std::isfinite(*period) && *period >= 0.0 && *period <= 60.0))
      return Status::InvalidArgument("--localization-period: must be in [0, 60] s");
    options.relocalize = *period > 0.0;
    if (options.relocalize)
      options.session.relocalize_period = options.session.near_relocalize_period = *period;
  }
  const std::string localizer = flags.Value("localizer").value_or("noise");
  if (localizer == "noise") {
    options.localizer = SimulatedLocalizer::kNoiseModel;
  } else if (localizer == "lidar") {
    options.localizer = SimulatedLocalizer::kLidar;
  } else {
    return Status::InvalidArgument("--localizer: '" + localizer + "' is not noise or lidar");
  }
  const StatusOr<long long> seed = flags.Integer("seed", 1);
  if (!seed.ok()) return seed.status();
  if (*seed < 0) return Status::InvalidArgument("--seed: must be >= 0");
  options.seed = static_cast<std::uint64_t>(*seed);
  if (std::string error; !options.IsValid(&error)) return Status::InvalidArgument(error);
  return Status::Ok();
}

StatusOr<SimulateDockRun> ParseRun(const CommandLine& flags) {
  if (!flags.positional().empty())
    return Status::InvalidArgument("unexpected argument '" + flags.positional().front() +
                                   "' (see --help)");
  if (flags.Has("goal") == flags.Has("pallet"))
    return Status::InvalidArgument("give exactly one of --pallet and --goal");
  SimulateDockRun run;
  PALLETDOCK_RETURN_IF_ERROR(ParseVehicleAndDisturbances(flags, &run));
  if (flags.Has("start")) {
    const StatusOr<Posture> s = PostureFlag(flags, "start");
    if (!s.ok()) return s.status();
    run.start = *s;
  }
  if (flags.Has("pallet")) {
    const StatusOr<std::vector<double>> p = flags.Doubles("pallet", 3, {2});
    if (!p.ok()) return p.status();
    run.pallet = Pose2d{(*p)[0], (*p)[1], (*p)[2]};
  } else {
    const StatusOr<Posture> goal = PostureFlag(flags, "goal");
    if (!goal.ok()) return goal.status();
    run.goal = *goal;
  }
  if (const auto plot = flags.Value("plot"); plot && !HasPngSuffix(*plot))
    return Status::InvalidArgument("--plot: '" + *plot + "' does not end in .png");
  return run;
}

StatusOr<DockingSimulationResult> Simulate(const SimulateDockRun& run) {
  if (run.pallet) return SimulateDocking(run.start, *run.pallet, run.options);
  const StatusOr<Path> plan = PathSolver(run.options.session.planner).Solve(run.start, run.goal);
  if (!plan.ok()) return plan.status();
  return SimulatePathFollowing(*plan, run.options);
}

void PrintSummary(const SimulateDockRun& run, const DockingSimulationResult& r) {
  std::printf("vehicle            %s (seed %llu, slip %.3g, odometry noise %.3g)\n",
              run.vehicle.c_str(), static_cast<unsigned long long>(run.options.seed),
              run.options.disturbance.slip, run.options.disturbance.odometry_noise);
  std::printf("state              %s%s%s\n", DockingStateName(r.final_state),
              r.reason.empty() ? "" : ": ", r.reason.c_str());
  if (run.pallet)
    std::printf("localizations      %d (%d re-localizations applied)\n", r.localizations,
                r.relocalizations_applied);
  std::printf("planned path       %.3f m in %zu segment(s); %.1f s driven\n", r.plan.Length(),
              r.plan.segments().size(), r.duration);
  std::printf("final longitudinal %+.1f mm\n", 1000.0 * r.final_longitudinal_error);
  std::printf("final lateral      %+.1f mm\n", 1000.0 * r.final_lateral_error);
  std::printf("final heading      %+.3f deg\n", RadToDeg(r.final_heading_error));
  std::printf("largest following  %.1f mm at s = %.2f m\n", 1000.0 * r.max_tracking_error,
              r.max_tracking_error_s);
}

// Writes --trajectory and --plot; false when one could not be written (said on stderr).
bool WriteFiles(const CommandLine& flags, const SimulateDockRun& run,
                const DockingSimulationResult& r) {
  bool ok = true;
  if (const auto file = flags.Value("trajectory"); file && !WriteTrajectory(*file, r)) {
    std::fprintf(stderr, "palletctl simulate-dock: %s: cannot write the trajectory\n",
                 file->c_str());
    ok = false;
  }
  if (const auto file = flags.Value("plot")) {
    char title[256];
    std::snprintf(title, sizeof(title),
                  "%s, seed %llu: %s; final lateral %.1f mm, heading %.2f deg; max following "
                  "error %.1f mm",
                  run.vehicle.c_str(), static_cast<unsigned long long>(run.options.seed),
                  DockingStateName(r.final_state), 1000.0 * r.final_lateral_error,
                  RadToDeg(r.final_heading_error), 1000.0 * r.max_tracking_error);
    if (Status s = WriteDockingPlot(*file, PlotOf(r, run.pallet, title)); !s.ok()) {
      std::fprintf(stderr, "palletctl simulate-dock: %s: cannot write the plot\n", file->c_str());
      ok = false;
    }
  }
  return ok;
}

}  // namespace

int RunSimulateDock(const std::vector<std::string>& args) {
  // The networked version of this simulation is its own command.
  for (const std::string& arg : args) {
    if (arg == "--server" || arg.rfind("--server=", 0) == 0) {
      std::fprintf(stderr,
                   "palletctl simulate-dock: simulates in this process only (--local); to dock "
                   "a simulated truck through a server use palletctl dock --server HOST:PORT "
                   "--simulate\n");
      return kExitBadInput;
    }
  }
  CommandLine flags;
  const CommandSpec spec = SimulateDockSpec();
  if (const std::optional<int> done = ParseCommandLine(spec, args, &flags)) return *done;
  if (!flags.Has("local")) {
    std::fprintf(stderr,
                 "palletctl simulate-dock: give --local to simulate in this process (see palletctl "
                 "%s --help)\n",
                 spec.name);
    return kExitBadInput;
  }
  const StatusOr<SimulateDockRun> run = ParseRun(flags);
  if (!run.ok()) {
    std::fprintf(stderr, "palletctl simulate-dock: %s\n", run.status().message().c_str());
    return kExitBadInput;
  }
  const StatusOr<DockingSimulationResult> result = Simulate(*run);
  if (!result.ok()) {
    std::fprintf(stderr, "palletctl simulate-dock: %s\n", result.status().message().c_str());
    return result.status().code() == StatusCode::kInvalidArgument ? kExitBadInput : kExitFailure;
  }
  int status = result->final_state == DockingState::kDocked ? kExitOk : kExitFailure;
  if (!WriteFiles(flags, *run, *result)) status = kExitFailure;
  if (flags.Has("json")) {
    std::printf("%s\n",
                MessageToJson(DockingSummaryToProto(*result, run->vehicle, run->options.seed, 0.05))
                    .c_str());
    return status;
  }
  PrintSummary(*run, *result);
  return status;
}

}  // namespace palletdock::palletctl
