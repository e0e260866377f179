// palletctl simulate-dock: closed-loop PC-Sliding docking in simulation, with
// a plot like the paper's Fig. 11 (planned and driven paths) and Fig. 12
// (following error over path length).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "client/palletctl/command_line.h"
#include "client/palletctl/commands.h"
#include "core/geometry/angle.h"
#include "core/model/builtin_models.h"
#include "core/sim/docking_simulation.h"
#include "proto/convert/json_io.h"
#include "proto/convert/sim/docking_summary_adapter.h"
#include "proto/convert/path_adapter.h"

namespace palletdock::palletctl {
namespace {

constexpr char kUsage[] =
    "usage: palletctl simulate-dock --local (--pallet x,y,theta | --goal x,y,theta,kappa)\n"
    "                               [--start x,y,theta,kappa] [--vehicle forklift|diff]\n"
    "                               [--slip 0.02] [--odometry-noise 0.01] [--seed N]\n"
    "                               [--localization-period S] [--json]\n"
    "                               [--plot FILE.png] [--trajectory FILE.csv]\n"
    "\n"
    "Plans to the pallet's fork-entry posture (or to a goal posture) and drives a\n"
    "simulated vehicle there with the PC-Sliding controller; prints the true final\n"
    "longitudinal, lateral and heading errors and the largest following error.\n"
    "Metres, 1/m; angles in radians, or degrees with a deg suffix (0.15 or 8.6deg).\n"
    "\n"
    "  --local                  simulate in this process\n"
    "  (through a server: palletctl dock --server HOST:PORT --simulate)\n"
    "  --pallet x,y,theta       pallet pose (docs/formats.md's pallet frame), metres, radians\n"
    "  --goal x,y,theta,kappa   follow a path to this posture instead (e.g. Fig. 11),\n"
    "                           m, m, rad, 1/m\n"
    "  --start x,y,theta,kappa  true start posture, m, m, rad, 1/m (default 0,0,0,0)\n"
    "  --vehicle NAME           forklift (tricycle, default) or diff (1.1 m mockup)\n"
    "  --slip S                 mean wheel slip ratio (default 0.02)\n"
    "  --odometry-noise N       relative encoder noise per reading (default 0.01)\n"
    "  --localization-period S  seconds between pallet re-localisation fixes\n"
    "                           (default 0.1; 0: odometry only)\n"
    "  --seed N                 seed of the disturbances (default 1)\n"
    "  --json                   print the run as one line of JSON\n"
    "  --plot FILE.png          planned and driven paths, pallet, following error\n"
    "  --trajectory FILE.csv    one row per control cycle\n"
    "  --help                   this text\n"
    "\n"
    "Exit status: 0 when the vehicle docked, 1 when it aborted (the reason is\n"
    "printed) or a file could not be written, 2 for bad input.\n";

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

// Fig. 11 (map: planned path, driven path, pallet) above Fig. 12 (true
// lateral following error over the planned path's arc length).
bool WritePlot(const std::string& file, const DockingSimulationResult& r,
               const std::vector<std::vector<Eigen::Vector2d>>& pallet_blocks,
               const std::string& title) {
  constexpr int kWidth = 1000, kMapHeight = 620, kErrorHeight = 300, kMargin = 50;
  cv::Mat image(kMapHeight + kErrorHeight, kWidth, CV_8UC3, cv::Scalar(255, 255, 255));
  const std::vector<PathSample> planned = r.plan.Sample(0.01);
  double lo_x = HUGE_VAL, hi_x = -HUGE_VAL, lo_y = HUGE_VAL, hi_y = -HUGE_VAL;
  auto grow = [&](double x, double y) {
    lo_x = std::min(lo_x, x), hi_x = std::max(hi_x, x), lo_y = std::min(lo_y, y),
    hi_y = std::max(hi_y, y);
  };
  for (const PathSample& p : planned) grow(p.posture.x, p.posture.y);
  for (const DockingTrace& t : r.trace) grow(t.truth.x, t.truth.y);
  for (const auto& block : pallet_blocks)
    for (const Eigen::Vector2d& c : block) grow(c.x(), c.y());
  const double scale = std::min((kWidth - 2 * kMargin) / std::max(hi_x - lo_x, 0.5),
                                (kMapHeight - 2 * kMargin) / std::max(hi_y - lo_y, 0.5));
  const double cx = 0.5 * (lo_x + hi_x), cy = 0.5 * (lo_y + hi_y);
  auto to_pixel = [&](double x, double y) {
    return cv::Point(static_cast<int>(std::lround(kWidth / 2 + (x - cx) * scale)),
                     static_cast<int>(std::lround(kMapHeight / 2 - (y - cy) * scale)));
  };
  // Drawing into the map's own view keeps its lines out of the error panel.
  cv::Mat map = image(cv::Rect(0, 0, kWidth, kMapHeight));
  // Half-metre grid.
  for (double gx = std::floor(lo_x - 1); gx <= hi_x + 1; gx += 0.5)
    cv::line(map, to_pixel(gx, lo_y - 1), to_pixel(gx, hi_y + 1), cv::Scalar(235, 235, 235));
  for (double gy = std::floor(lo_y - 1); gy <= hi_y + 1; gy += 0.5)
    cv::line(map, to_pixel(lo_x - 1, gy), to_pixel(hi_x + 1, gy), cv::Scalar(235, 235, 235));
  for (const auto& block : pallet_blocks) {
    std::vector<cv::Point> poly;
    for (const Eigen::Vector2d& c : block) poly.push_back(to_pixel(c.x(), c.y()));
    cv::fillConvexPoly(map, poly, cv::Scalar(60, 110, 170));
  }
  for (size_t i = 1; i < planned.size(); ++i)
    cv::line(map, to_pixel(planned[i - 1].posture.x, planned[i - 1].posture.y),
             to_pixel(planned[i].posture.x, planned[i].posture.y), cv::Scalar(200, 90, 20), 3,
             cv::LINE_AA);
  for (size_t i = 1; i < r.trace.size(); ++i)
    cv::line(map, to_pixel(r.trace[i - 1].truth.x, r.trace[i - 1].truth.y),
             to_pixel(r.trace[i].truth.x, r.trace[i].truth.y), cv::Scalar(30, 30, 220), 1,
             cv::LINE_AA);
  const Posture& goal = r.goal;
  cv::circle(map, to_pixel(r.plan.start().x, r.plan.start().y), 5, cv::Scalar(0, 0, 0), 2);
  cv::arrowedLine(
      map, to_pixel(goal.x, goal.y),
      to_pixel(goal.x + 0.3 * std::cos(goal.theta), goal.y + 0.3 * std::sin(goal.theta)),
      cv::Scalar(0, 140, 0), 2, cv::LINE_AA, 0, 0.3);
  const cv::Scalar ink(30, 30, 30);
  cv::putText(map, title, cv::Point(15, 25), cv::FONT_HERSHEY_SIMPLEX, 0.55, ink, 1, cv::LINE_AA);
  cv::line(map, cv::Point(15, 45), cv::Point(45, 45), cv::Scalar(200, 90, 20), 3);
  cv::putText(map, "planned", cv::Point(52, 50), cv::FONT_HERSHEY_SIMPLEX, 0.5, ink, 1,
              cv::LINE_AA);
  cv::line(map, cv::Point(135, 45), cv::Point(165, 45), cv::Scalar(30, 30, 220), 1);
  cv::putText(map, "driven (true)", cv::Point(172, 50), cv::FONT_HERSHEY_SIMPLEX, 0.5, ink, 1,
              cv::LINE_AA);
  cv::putText(map, "grid 0.5 m", cv::Point(300, 50), cv::FONT_HERSHEY_SIMPLEX, 0.5, ink, 1,
              cv::LINE_AA);

  // Following error panel.
  const int top = kMapHeight + 30, bottom = kMapHeight + kErrorHeight - 40;
  const int left = 80, right = kWidth - 30;
  double max_error_mm = 1.0;
  for (const DockingTrace& t : r.trace)
    max_error_mm = std::max(max_error_mm, 1000.0 * std::abs(t.true_lateral_error));
  max_error_mm = std::ceil(max_error_mm);
  const double length = std::max(r.plan.Length(), 0.1);
  auto err_pixel = [&](double s, double e_mm) {
    return cv::Point(
        static_cast<int>(left + (right - left) * std::clamp(s / length, 0.0, 1.05)),
        static_cast<int>((top + bottom) / 2 - (bottom - top) / 2 * e_mm / max_error_mm));
  };
  cv::line(image, cv::Point(0, kMapHeight), cv::Point(kWidth, kMapHeight), ink, 1);
  cv::rectangle(image, cv::Point(left, top), cv::Point(right, bottom), cv::Scalar(200, 200, 200));
  cv::line(image, err_pixel(0, 0), err_pixel(length, 0), cv::Scalar(160, 160, 160));
  for (size_t i = 1; i < r.trace.size(); ++i)
    cv::line(image, err_pixel(r.trace[i - 1].s, 1000.0 * r.trace[i - 1].true_lateral_error),
             err_pixel(r.trace[i].s, 1000.0 * r.trace[i].true_lateral_error),
             cv::Scalar(30, 30, 220), 1, cv::LINE_AA);
  char text[160];
  std::snprintf(text, sizeof(text), "+%.0f mm", max_error_mm);
  cv::putText(image, text, cv::Point(10, top + 10), cv::FONT_HERSHEY_SIMPLEX, 0.45, ink, 1,
              cv::LINE_AA);
  std::snprintf(text, sizeof(text), "-%.0f mm", max_error_mm);
  cv::putText(image, text, cv::Point(10, bottom), cv::FONT_HERSHEY_SIMPLEX, 0.45, ink, 1,
              cv::LINE_AA);
  std::snprintf(text, sizeof(text), "lateral following error over path length s (0 - %.2f m)",
                length);
  cv::putText(image, text, cv::Point(left, bottom + 28), cv::FONT_HERSHEY_SIMPLEX, 0.5, ink, 1,
              cv::LINE_AA);
  return cv::imwrite(file, image);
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
  if (const std::optional<int> done =
          ParseCommandLine("simulate-dock", args,
                           {"pallet", "goal", "start", "vehicle", "slip", "odometry-noise", "seed",
                            "plot", "trajectory", "localization-period"},
                           {"local", "json"}, kUsage, &flags))
    return *done;
  if (!flags.Has("local")) {
    std::fprintf(stderr, "palletctl simulate-dock: give --local to simulate in this process\n\n%s",
                 kUsage);
    return kExitBadInput;
  }
  auto bad = [](const Status& s) {
    std::fprintf(stderr, "palletctl simulate-dock: %s\n", s.message().c_str());
    return kExitBadInput;
  };
  if (!flags.positional().empty())
    return bad(Status::InvalidArgument("unexpected argument '" + flags.positional().front() +
                                       "' (see --help)"));
  if (flags.Has("goal") == flags.Has("pallet"))
    return bad(Status::InvalidArgument("give exactly one of --pallet and --goal"));

  DockingSimulationOptions options;
  const std::string vehicle = flags.Value("vehicle").value_or("forklift");
  if (vehicle == "forklift") {
    options.vehicle = VehicleKind::kForklift;
  } else if (vehicle == "diff") {
    options.vehicle = VehicleKind::kDifferentialDrive;
  } else {
    return bad(Status::InvalidArgument("--vehicle: '" + vehicle + "' is not forklift or diff"));
  }
  for (auto [flag, target] : {std::pair{"slip", &options.disturbance.slip},
                              std::pair{"odometry-noise", &options.disturbance.odometry_noise},
                              std::pair{"localization-period", &options.localization_period}}) {
    const StatusOr<double> v = flags.Double(flag, *target);
    if (!v.ok()) return bad(v.status());
    *target = *v;
  }
  const StatusOr<long long> seed = flags.Integer("seed", 1);
  if (!seed.ok()) return bad(seed.status());
  if (*seed < 0) return bad(Status::InvalidArgument("--seed: must be >= 0"));
  options.seed = static_cast<std::uint64_t>(*seed);
  std::string error;
  if (!options.IsValid(&error)) {
    // Name the flag the option came from.
    if (error.rfind("slip", 0) == 0) error = "--slip: " + error.substr(6);
    if (error.rfind("odometry_noise", 0) == 0) error = "--odometry-noise: " + error.substr(16);
    if (error.rfind("localization_period", 0) == 0)
      error = "--localization-period: " + error.substr(21);
    return bad(Status::InvalidArgument(error));
  }
  Posture start;
  if (flags.Has("start")) {
    const StatusOr<Posture> s = PostureFlag(flags, "start");
    if (!s.ok()) return bad(s.status());
    start = *s;
  }

  StatusOr<DockingSimulationResult> result = Status::Internal("not simulated");
  std::vector<std::vector<Eigen::Vector2d>> blocks;
  if (flags.Has("pallet")) {
    const StatusOr<std::vector<double>> p = flags.Doubles("pallet", 3, {2});
    if (!p.ok()) return bad(p.status());
    const Pose2d pallet{(*p)[0], (*p)[1], (*p)[2]};
    result = SimulateDocking(start, pallet, options);
    const StatusOr<PalletModel> model = BuiltinModel(kDefaultModelName);
    if (model.ok()) {
      for (const PalletBlock& b : model->blocks()) {
        std::vector<Eigen::Vector2d> corners;
        for (auto [u, v] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}})
          corners.push_back(pallet.Transform({b.x + 0.5 * u * b.depth, b.y + 0.5 * v * b.width}));
        blocks.push_back(corners);
      }
    }
  } else {
    const StatusOr<Posture> goal = PostureFlag(flags, "goal");
    if (!goal.ok()) return bad(goal.status());
    const StatusOr<Path> plan = PathSolver(options.planner).Solve(start, *goal);
    if (!plan.ok()) {
      std::fprintf(stderr, "palletctl simulate-dock: %s\n", plan.status().message().c_str());
      return plan.status().code() == StatusCode::kInvalidArgument ? kExitBadInput : kExitFailure;
    }
    result = SimulatePathFollowing(*plan, options);
  }
  if (!result.ok()) {
    std::fprintf(stderr, "palletctl simulate-dock: %s\n", result.status().message().c_str());
    return result.status().code() == StatusCode::kInvalidArgument ? kExitBadInput : kExitFailure;
  }
  const DockingSimulationResult& r = *result;

  int status = r.final_state == DockingState::kDocked ? kExitOk : kExitFailure;
  if (const auto file = flags.Value("trajectory"); file && !WriteTrajectory(*file, r)) {
    std::fprintf(stderr, "palletctl simulate-dock: %s: cannot write the trajectory\n",
                 file->c_str());
    status = kExitFailure;
  }
  if (const auto file = flags.Value("plot")) {
    char title[256];
    std::snprintf(title, sizeof(title),
                  "%s, seed %llu: %s; final lateral %.1f mm, heading %.2f deg; max following "
                  "error %.1f mm",
                  vehicle.c_str(), static_cast<unsigned long long>(options.seed),
                  DockingStateName(r.final_state), 1000.0 * r.final_lateral_error,
                  RadToDeg(r.final_heading_error), 1000.0 * r.max_tracking_error);
    if (!WritePlot(*file, r, blocks, title)) {
      std::fprintf(stderr, "palletctl simulate-dock: %s: cannot write the plot\n", file->c_str());
      status = kExitFailure;
    }
  }
  if (flags.Has("json")) {
    std::printf("%s\n",
                MessageToJson(DockingSummaryToProto(r, vehicle, options.seed, 0.05)).c_str());
    return status;
  }
  std::printf("vehicle            %s (seed %llu, slip %.3g, odometry noise %.3g)\n",
              vehicle.c_str(), static_cast<unsigned long long>(options.seed),
              options.disturbance.slip, options.disturbance.odometry_noise);
  std::printf("state              %s%s%s\n", DockingStateName(r.final_state),
              r.reason.empty() ? "" : ": ", r.reason.c_str());
  std::printf("planned path       %.3f m in %zu segment(s); %.1f s driven\n", r.plan.Length(),
              r.plan.segments().size(), r.duration);
  std::printf("final longitudinal %+.1f mm\n", 1000.0 * r.final_longitudinal_error);
  std::printf("final lateral      %+.1f mm\n", 1000.0 * r.final_lateral_error);
  std::printf("final heading      %+.3f deg\n", RadToDeg(r.final_heading_error));
  std::printf("largest following  %.1f mm at s = %.2f m\n", 1000.0 * r.max_tracking_error,
              r.max_tracking_error_s);
  return status;
}

}  // namespace palletdock::palletctl
