// palletctl plan: a polynomial-curvature path between two postures, or to the
// docking posture of a pallet (docs/formats.md "Path (JSON)").
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "client/lib/palletdock_client.h"
#include "client/palletctl/command_line.h"
#include "client/palletctl/commands.h"
#include "client/palletctl/tls_flags.h"
#include "core/geometry/angle.h"
#include "core/planning/docking_goal.h"
#include "core/planning/path_solver.h"
#include "core/planning/velocity_profile.h"
#include "proto/convert/path_adapter.h"

namespace palletdock::palletctl {
namespace {

// Spacing of the --json samples, m.
constexpr double kDefaultSampleStep = 0.05;

// The command line of `palletctl plan`: its flags, their help and defaults.
CommandSpec PlanSpec() {
  const PathSolverOptions solver;
  const DockingGoalOptions goal;
  return {"plan",
          "usage: palletctl plan (--local | --server HOST:PORT) [--start x,y,theta,kappa] (--goal "
          "x,y,theta,kappa |\n"
          "                      --pallet x,y,theta) [--json] [--sample-step M]\n"
          "                      [--standoff M] [--approach-length M]\n"
          "                      [--max-curvature K] [--max-curvature-rate R]\n"
          "\n"
          "Plans a forward, curvature-continuous path of cubic-curvature segments from\n"
          "the start posture to the goal posture, or to the fork-entry posture of a pallet\n"
          "whose pose is given in the start's frame. Metres, 1/m; angles (theta) in\n"
          "radians, or in degrees with a deg suffix: --pallet 2.5,1.8,82.2deg.\n"
          "\n",
          {
              {"local", "", "plan in this process"},
              {"server", "HOST:PORT", "ask a palletdockd server (same answer as --local)"},
              {"start", "x,y,theta,kappa", "start posture, m, m, rad, 1/m",
               "0,0,0,0: the vehicle frame"},
              {"goal", "x,y,theta,kappa", "goal posture, m, m, rad, 1/m"},
              {"pallet", "x,y,theta",
               "pallet pose, m, m, rad (docs/formats.md's pallet frame) instead of --goal"},
              {"standoff", "M", "with --pallet: final posture this far before the front face, m",
               cli::FormatNumber(goal.standoff)},
              {"approach-length", "M", "with --pallet: straight final approach, m",
               cli::FormatNumber(goal.final_approach_length)},
              {"max-curvature", "K", "vehicle limit, 1/m",
               cli::FormatNumber(solver.limits.max_curvature)},
              {"max-curvature-rate", "R", "vehicle limit on dkappa/ds, 1/m^2",
               cli::FormatNumber(solver.limits.max_curvature_rate)},
              {"sample-step", "M", "spacing of the samples in --json output, m",
               cli::FormatNumber(kDefaultSampleStep)},
              {"json", "", "print the path as one line of JSON (docs/formats.md)"},
          },
          "\n"
          "Exit status: 0 when a path was planned, 2 for bad input (the message names the\n"
          "flag or field), 1 when the goal is infeasible within the limits (the message\n"
          "says why).\n"};
}

StatusOr<Posture> PostureFlag(const CommandLine& flags, const std::string& name) {
  const StatusOr<std::vector<double>> v = flags.Doubles(name, 4, {2});
  if (!v.ok()) return v.status();
  return Posture{(*v)[0], (*v)[1], (*v)[2], (*v)[3]};
}

// The PlanPath call of the flags; the server's defaults are --local's.
v1::PlanPathCall PlanCall(const Posture& start, const CommandLine& flags,
                          const PathSolverOptions& options, const DockingGoalOptions& docking,
                          double sample_step) {
  v1::PlanPathCall call;
  *call.mutable_start() = PostureToProto(start);
  if (flags.Has("goal")) {
    *call.mutable_goal() = PostureToProto(*PostureFlag(flags, "goal"));
  } else {
    const std::vector<double> p = *flags.Doubles("pallet", 3, {2});
    v1::Pose2D* pallet = call.mutable_pallet();
    pallet->set_x(p[0]);
    pallet->set_y(p[1]);
    pallet->set_theta(NormalizeAngle(p[2]));  // every reported angle is in (-pi, pi]
    call.set_standoff(docking.standoff);
    call.set_final_approach_length(docking.final_approach_length);
  }
  call.mutable_vehicle()->set_max_curvature(options.limits.max_curvature);
  call.mutable_vehicle()->set_max_curvature_rate(options.limits.max_curvature_rate);
  call.set_sample_step(sample_step);
  return call;
}

// What a planner's reason calls each limit: this command's flag and the
// server's config key (the core names limits by the names it is given).
constexpr const char* kCurvatureLimitName =
    "the curvature limit (--max-curvature; palletdockd config key planner.max_curvature)";
constexpr const char* kCurvatureRateLimitName =
    "the curvature rate limit (--max-curvature-rate; palletdockd config key "
    "planner.max_curvature_rate)";

// The server names a limit the request set by its field (docs/api.md,
// PlanPathReply.reason); this command sets those fields from its flags, so
// it names the flags instead.
std::string WithFlagNames(std::string reason) {
  for (const auto& [from, to] :
       {std::pair<std::string, std::string>{"the request's vehicle.max_curvature_rate",
                                            kCurvatureRateLimitName},
        {"the request's vehicle.max_curvature", kCurvatureLimitName}}) {
    for (size_t at = reason.find(from); at != std::string::npos; at = reason.find(from, at)) {
      // ...max_curvature is a prefix of ...max_curvature_rate.
      if (reason.compare(at, from.size() + 1, from + "_") == 0) {
        at += from.size();
        continue;
      }
      reason.replace(at, from.size(), to);
      at += to.size();
    }
  }
  return reason;
}

// Bad input: the message on stderr, exit status 2.
int BadInput(const Status& s) {
  std::fprintf(stderr, "palletctl plan: %s\n", s.message().c_str());
  return kExitBadInput;
}

// What the flags ask for besides the goal.
struct PlanRequest {
  Posture start;
  PathSolverOptions options;
  DockingGoalOptions docking;
  double sample_step = kDefaultSampleStep;
};

StatusOr<PlanRequest> PlanRequestFromFlags(const CommandLine& flags) {
  PlanRequest request;
  if (flags.Has("start")) {
    const StatusOr<Posture> s = PostureFlag(flags, "start");
    if (!s.ok()) return s.status();
    request.start = *s;
  }
  for (auto [flag, target] :
       {std::pair{"max-curvature", &request.options.limits.max_curvature},
        std::pair{"max-curvature-rate", &request.options.limits.max_curvature_rate},
        std::pair{"standoff", &request.docking.standoff},
        std::pair{"approach-length", &request.docking.final_approach_length},
        std::pair{"sample-step", &request.sample_step}}) {
    const StatusOr<double> v = flags.Double(flag, *target);
    if (!v.ok()) return v.status();
    *target = *v;
  }
  // The ranges of palletdockd's planner.max_curvature and
  // max_curvature_rate, declared with the limits; "a positive number" as
  // docs/formats.md gives it.
  for (const auto& [flag, value, range] :
       {std::tuple{"max-curvature", request.options.limits.max_curvature,
                   VehicleLimits::kMaxCurvatureRange},
        std::tuple{"max-curvature-rate", request.options.limits.max_curvature_rate,
                   VehicleLimits::kMaxCurvatureRateRange}}) {
    if (!range.Contains(value))
      return Status::InvalidArgument(std::string("--") + flag + ": must be a positive number");
  }
  request.options.limits.max_curvature_name = kCurvatureLimitName;
  request.options.limits.max_curvature_rate_name = kCurvatureRateLimitName;
  std::string error;
  if (!request.options.IsValid(&error)) return Status::InvalidArgument(error);
  if (!(request.sample_step > 0.0))
    return Status::InvalidArgument("--sample-step: must be positive");
  return request;
}

// A planned path with its goal and how it was solved.
struct Planned {
  StatusOr<Path> path = Status::Internal("not planned");
  Posture goal;
  PathSolveSummary summary;
  std::optional<double> duration;  // the server's, s
};

// Asks the server. An exit status when the command is done (an error, or
// the --json path printed), nullopt with `planned` filled otherwise.
std::optional<int> PlanOnServer(const CommandLine& flags, const PlanRequest& request,
                                Planned* planned) {
  if (flags.Has("goal") && !PostureFlag(flags, "goal").ok())
    return BadInput(PostureFlag(flags, "goal").status());
  if (flags.Has("pallet") && !flags.Doubles("pallet", 3, {2}).ok())
    return BadInput(flags.Doubles("pallet", 3, {2}).status());
  const StatusOr<client::TlsOptions> tls = TlsFromFlags(flags);
  if (!tls.ok()) return BadInput(tls.status());
  client::PalletdockClient client(*flags.Value("server"), *tls);
  v1::PlanPathReply reply;
  const grpc::Status status = client.PlanPath(
      PlanCall(request.start, flags, request.options, request.docking, request.sample_step),
      &reply);
  if (!status.ok()) {
    std::fprintf(stderr, "palletctl plan: server: %s\n",
                 client::DescribeCallError(status, *flags.Value("server")).c_str());
    return status.error_code() == grpc::StatusCode::INVALID_ARGUMENT ? kExitBadInput : kExitFailure;
  }
  if (!reply.feasible()) {
    std::fprintf(stderr, "palletctl plan: %s\n", WithFlagNames(reply.reason()).c_str());
    return kExitFailure;
  }
  if (flags.Has("json")) {
    std::printf("%s\n", PathToJson(reply.path()).c_str());
    return kExitOk;
  }
  planned->path = PathFromProto(reply.path());
  if (!planned->path.ok()) return BadInput(planned->path.status());
  planned->goal = *PostureFromProto(reply.path().goal());
  planned->summary.method = reply.method();
  planned->summary.newton_iterations = reply.newton_iterations();
  planned->duration = reply.path().duration();
  return std::nullopt;
}

// Plans in this process, to --goal or to --pallet's docking posture. An
// exit status for bad flags, nullopt with `planned` filled otherwise (its
// path an error when planning failed).
std::optional<int> PlanLocally(const CommandLine& flags, const PlanRequest& request,
                               Planned* planned) {
  const PathSolver solver(request.options);
  if (flags.Has("goal")) {
    const StatusOr<Posture> g = PostureFlag(flags, "goal");
    if (!g.ok()) return BadInput(g.status());
    planned->goal = *g;
    planned->path = solver.Solve(request.start, planned->goal, &planned->summary);
    return std::nullopt;
  }
  const StatusOr<std::vector<double>> p = flags.Doubles("pallet", 3, {2});
  if (!p.ok()) return BadInput(p.status());
  // Every angle reported is in (-pi, pi], the goal's too.
  const StatusOr<DockingGoal> docking_goal =
      ComputeDockingGoal({(*p)[0], (*p)[1], NormalizeAngle((*p)[2])}, request.docking);
  if (!docking_goal.ok()) return BadInput(docking_goal.status());
  planned->goal = docking_goal->entry;
  planned->path = PlanDockingPath(solver, request.start, *docking_goal);
  return std::nullopt;
}

// The table for people: start, goal and end postures, the end error, the
// length and duration, and the segments' coefficients.
void PrintPlan(const Posture& start, const Planned& planned, double duration) {
  const Path& path = *planned.path;
  const Posture& goal = planned.goal;
  const Posture end = path.End();
  std::printf("posture  %10s %10s %10s %8s %10s\n", "x [m]", "y [m]", "theta [rad]", "[deg]",
              "kappa [1/m]");
  for (const auto& [name, p] :
       {std::pair{"start", start}, std::pair{"goal", goal}, std::pair{"end", end}}) {
    std::printf("%-8s %10.4f %10.4f %11.4f %8.2f %11.4f\n", name, p.x, p.y, p.theta,
                RadToDeg(p.theta), p.kappa);
  }
  std::printf("end error %.2g m, %.2g rad, %.2g 1/m\n", std::hypot(end.x - goal.x, end.y - goal.y),
              std::abs(AngleDifference(end.theta, goal.theta)), std::abs(end.kappa - goal.kappa));
  std::printf("length   %.4f m in %zu segment(s), %.1f s at the planned speeds\n", path.Length(),
              path.segments().size(), duration);
  if (!planned.summary.method.empty()) {
    std::printf("solved   from the %s seed, %d Newton iterations\n", planned.summary.method.c_str(),
                planned.summary.newton_iterations);
  }
  std::printf(
      "\nsegments: curvature kappa(s) = a + b s + c s^2 + d s^3 for s in [0, length], "
      "s the arc length from the segment's start\n");
  std::printf("  # %12s %12s %12s %12s %11s\n", "a [1/m]", "b [1/m^2]", "c [1/m^3]", "d [1/m^4]",
              "length [m]");
  for (size_t i = 0; i < path.segments().size(); ++i) {
    const CurvatureSegment& s = path.segments()[i];
    std::printf("%3zu %12.6g %12.6g %12.6g %12.6g %11.4f\n", i, s.a, s.b, s.c, s.d, s.length);
  }
}

}  // namespace

int RunPlan(const std::vector<std::string>& args) {
  CommandLine flags;
  const CommandSpec spec = PlanSpec();
  if (const std::optional<int> done = ParseCommandLine(spec, args, &flags)) return *done;
  if (flags.Has("server") == flags.Has("local")) {
    std::fprintf(stderr,
                 "palletctl plan: give --local (plan in this process) or --server HOST:PORT "
                 "(see palletctl %s --help)\n",
                 spec.name);
    return kExitBadInput;
  }
  if (!flags.positional().empty()) {
    std::fprintf(stderr, "palletctl plan: unexpected argument '%s' (see --help)\n",
                 flags.positional().front().c_str());
    return kExitBadInput;
  }
  if (flags.Has("goal") == flags.Has("pallet"))
    return BadInput(Status::InvalidArgument("give exactly one of --goal and --pallet"));
  const StatusOr<PlanRequest> request = PlanRequestFromFlags(flags);
  if (!request.ok()) return BadInput(request.status());

  Planned planned;
  if (const std::optional<int> done = flags.Has("server") ? PlanOnServer(flags, *request, &planned)
                                                          : PlanLocally(flags, *request, &planned))
    return *done;
  if (!planned.path.ok()) {
    std::fprintf(stderr, "palletctl plan: %s\n", planned.path.status().message().c_str());
    return planned.path.status().code() == StatusCode::kInvalidArgument ? kExitBadInput
                                                                        : kExitFailure;
  }
  const StatusOr<VelocityProfile> profile = VelocityProfile::Compute(*planned.path, {});
  if (!profile.ok()) return BadInput(profile.status());
  if (flags.Has("json")) {
    std::printf("%s\n", PathToJson(PathToProto(*planned.path, planned.goal, request->sample_step,
                                               &*profile))
                            .c_str());
    return kExitOk;
  }
  PrintPlan(request->start, planned, planned.duration.value_or(profile->Duration()));
  return kExitOk;
}

}  // namespace palletdock::palletctl
