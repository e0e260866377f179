// palletdockd on loopback, started as a user starts it, driven through the
// client library and the palletctl binary.
#include <gtest/gtest.h>
#include <signal.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <future>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "client/lib/palletdock_client.h"
#include "client/palletctl/simulated_truck.h"
#include "core/common/random.h"
#include "core/localize/localizer.h"
#include "core/model/builtin_models.h"
#include "core/planning/path_solver.h"
#include "core/sim/lidar_simulator.h"
#include "core/sim/scene_generator.h"
#include "proto/convert/colour_model_adapter.h"
#include "proto/convert/localize_adapter.h"
#include "proto/convert/model_adapter.h"
#include "proto/convert/path_adapter.h"
#include "proto/convert/pose_adapter.h"
#include "proto/convert/request_files.h"
#include "proto/convert/scan_adapter.h"
#include "tests/server/server_process.h"
#include "tests/support/temp_dir.h"

namespace palletdock {
namespace {

using testing::MetricsText;
using testing::MetricSum;
using testing::RunCommand;
using testing::ServerProcess;

// A clean simulated scene with its truth: 10 scans of a SICK S3000 and a prior.
struct Scenario {
  LocalizeRequest request;
  Pose2d truth;
};

Scenario MakeScenario(std::uint64_t seed) {
  const GeneratedScene scene = *GenerateScene(SceneKind::kClean, seed);
  Scenario s;
  s.request.scans = *SimulateScans(scene.scene, SickS3000(), 10, Rng::Derive(seed, 1));
  s.request.prior = scene.prior;
  s.request.search = scene.search;
  s.truth = *scene.target;
  return s;
}

v1::LocalizeCall CallOf(const LocalizeRequest& request) {
  v1::LocalizeCall call;
  *call.mutable_request() = RequestToProto(request, "euro");
  return call;
}

// About half a second of work: a Monte Carlo covariance from 1000 re-fits.
v1::LocalizeCall SlowCall() {
  v1::LocalizeCall call = CallOf(MakeScenario(5).request);
  call.set_monte_carlo_samples(1000);
  return call;
}

class ServerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    server_ = new ServerProcess();
    // The config file as a user writes one; a small message limit so that the
    // limit can be hit without megabytes of test data.
    const std::string config = (ProcessTempDir() / "palletdockd_test_config.json").string();
    // The shipped colour model as a file, through vision.colour_model_file.
    const std::string colour = (ProcessTempDir() / "palletdockd_test_colour.json").string();
    std::ofstream(colour) << ColourModelToJson(DefaultPalletColourModel());
    std::ofstream(config) << R"({"limits": {"max_message_bytes": 1048576}, "drain_seconds": 5,
                                 "vision": {"colour_model_file": ")"
                          << colour << R"("}})";
    std::string error;
    ASSERT_TRUE(server_->Start({"--config", config}, &error)) << error;
  }
  static void TearDownTestSuite() {
    EXPECT_EQ(server_->Stop(SIGTERM, 15.0), 0);
    delete server_;
  }
  client::PalletdockClient Client() const { return client::PalletdockClient(server_->address()); }
  static ServerProcess* server_;
};
ServerProcess* ServerTest::server_ = nullptr;

TEST_F(ServerTest, HealthSaysServing) {
  client::PalletdockClient client = Client();
  bool serving = false;
  ASSERT_TRUE(client.CheckHealth(&serving).ok());
  EXPECT_TRUE(serving);
}

TEST_F(ServerTest, LocalizeFindsEachSimulatedPalletAsInProcess) {
  client::PalletdockClient client = Client();
  const Localizer local{LocalizerOptions{}};
  const PalletModel euro = *BuiltinModel("euro");
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const Scenario s = MakeScenario(seed);
    v1::LocalizeReply reply;
    const grpc::Status status = client.Localize(CallOf(s.request), &reply);
    ASSERT_TRUE(status.ok()) << status.error_message();
    ASSERT_TRUE(reply.result().accepted()) << reply.result().reason();
    const v1::Pose2D& pose = reply.result().pose();
    EXPECT_LT(std::hypot(pose.x() - s.truth.x, pose.y() - s.truth.y), 0.03) << "seed " << seed;
    EXPECT_LT(std::abs(AngleDifference(pose.theta(), s.truth.theta)), 0.03) << "seed " << seed;
    EXPECT_EQ(reply.diagnostics().scans(), 10);
    EXPECT_GT(reply.diagnostics().energy_evaluations(), 0);
    // The same seed in process gives the very same numbers.
    const LocalizeResult in_process = *local.Localize(s.request, euro);
    ASSERT_TRUE(in_process.accepted);
    EXPECT_EQ(pose.x(), in_process.pallets.front().pose.x);
    EXPECT_EQ(pose.y(), in_process.pallets.front().pose.y);
    EXPECT_EQ(pose.theta(), in_process.pallets.front().pose.theta);
    EXPECT_EQ(reply.result().covariance(4), in_process.pallets.front().covariance(1, 1));
  }
}

TEST_F(ServerTest, CallsInFlightOnOneQueueAnswerAsInProcess) {
  client::PalletdockClient client = Client();
  const Localizer local{LocalizerOptions{}};
  const PalletModel euro = *BuiltinModel("euro");
  // Three calls in flight at once from this one thread; they may end in any
  // order, each with its own scene's answer.
  struct Call {
    Scenario scene;
    grpc::ClientContext context;
    v1::LocalizeReply reply;
    grpc::Status status;
    std::unique_ptr<grpc::ClientAsyncResponseReader<v1::LocalizeReply>> reader;
    bool ended = false;
  };
  grpc::CompletionQueue queue;
  std::vector<std::unique_ptr<Call>> calls;
  for (std::uint64_t seed = 21; seed <= 23; ++seed) {
    calls.push_back(std::make_unique<Call>());
    Call& c = *calls.back();
    c.scene = MakeScenario(seed);
    c.context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
    c.reader =
        client.StartLocalize(&c.context, CallOf(c.scene.request), &c.reply, &c.status, &queue, &c);
  }
  for (size_t n = 0; n < calls.size(); ++n) {
    void* tag = nullptr;
    bool ok = false;
    ASSERT_TRUE(queue.Next(&tag, &ok));
    ASSERT_TRUE(ok);
    static_cast<Call*>(tag)->ended = true;
  }
  for (const auto& c : calls) {
    ASSERT_TRUE(c->ended);
    ASSERT_TRUE(c->status.ok()) << c->status.error_message();
    const LocalizeResult in_process = *local.Localize(c->scene.request, euro);
    ASSERT_TRUE(in_process.accepted);
    ASSERT_TRUE(c->reply.result().accepted()) << c->reply.result().reason();
    EXPECT_EQ(c->reply.result().pose().x(), in_process.pallets.front().pose.x);
    EXPECT_EQ(c->reply.result().pose().theta(), in_process.pallets.front().pose.theta);
  }
  queue.Shutdown();
  void* tag = nullptr;
  bool ok = false;
  while (queue.Next(&tag, &ok)) {
  }
}

// Strips "elapsed_ms":N, the only field allowed to differ.
std::string WithoutElapsed(std::string json) {
  const size_t at = json.find("\"elapsed_ms\":");
  if (at == std::string::npos) return json;
  const size_t end = json.find_first_of(",}", at);
  return json.erase(at, end - at + 1);
}

TEST_F(ServerTest, PalletctlServerPrintsWhatLocalPrints) {
  const std::string dir = ProcessTempDir().string();
  std::vector<std::string> files;
  for (std::uint64_t seed : {11, 12, 13}) {
    files.push_back(dir + "/server_vs_local_" + std::to_string(seed) + ".json");
    std::ofstream(files.back()) << LocalizeRequestToJson(MakeScenario(seed).request, "euro");
  }
  std::string args;
  for (const std::string& f : files) args += " " + f;
  for (const char* seed : {"1", "7"}) {
    std::string local, remote;
    ASSERT_EQ(RunCommand(std::string(PALLETCTL_PATH) + " localize --json --seed " + seed +
                             " --local" + args,
                         &local),
              0);
    ASSERT_EQ(RunCommand(std::string(PALLETCTL_PATH) + " localize --json --seed " + seed +
                             " --server " + server_->address() + args,
                         &remote),
              0);
    std::istringstream l(local), r(remote);
    int lines = 0;
    for (std::string a, b; std::getline(l, a) && std::getline(r, b); ++lines)
      EXPECT_EQ(WithoutElapsed(a), WithoutElapsed(b));
    EXPECT_EQ(lines, 3);
  }
  // With images: the server runs the same colour filter on the bytes sent.
  const std::string vision = dir + "/server_vs_local_vision";
  std::string out;
  ASSERT_EQ(RunCommand(std::string(PALLETCTL_PATH) +
                           " simulate-scan --kind boxes --seed 3 "
                           "--count 3 --image --out " +
                           vision,
                       &out),
            0);
  const std::string vision_args = " --image-dir " + vision + " --calib " + vision + "/calib.json " +
                                  vision + "/scene-0001.json " + vision + "/scene-0002.json " +
                                  vision + "/scene-0003.json";
  {
    std::string local, remote;
    ASSERT_EQ(
        RunCommand(std::string(PALLETCTL_PATH) + " localize --json --local" + vision_args, &local),
        0);
    ASSERT_EQ(RunCommand(std::string(PALLETCTL_PATH) + " localize --json --server " +
                             server_->address() + vision_args,
                         &remote),
              0);
    std::istringstream l(local), r(remote);
    int lines = 0;
    for (std::string a, b; std::getline(l, a) && std::getline(r, b); ++lines)
      EXPECT_EQ(WithoutElapsed(a), WithoutElapsed(b));
    EXPECT_EQ(lines, 3);
  }

  // A colour model learned by calibrate colour, sent with each call: the
  // server answers as --local does, says how vision took part and counts it.
  const std::string pine = dir + "/server_vs_local_pine";
  ASSERT_EQ(RunCommand(std::string(PALLETCTL_PATH) +
                           " simulate-scan --kind clean --seed 51 --count 4 --image "
                           "--pallet-look new-pine --out " +
                           pine + "/clean && " + PALLETCTL_PATH +
                           " simulate-scan --kind boxes --seed 61 --count 3 --image "
                           "--pallet-look new-pine --wood-boxes 0.5 --out " +
                           pine + "/boxes && " + PALLETCTL_PATH + " calibrate colour --calib " +
                           pine + "/clean/calib.json --out " + pine + "/colour.json " + pine +
                           "/clean/scene-0001.json " + pine + "/clean/scene-0002.json " + pine +
                           "/clean/scene-0003.json " + pine + "/clean/scene-0004.json",
                       &out),
            0)
      << out;
  {
    const std::string args = " --image-dir " + pine + "/boxes --calib " + pine +
                             "/clean/calib.json --colour-model " + pine + "/colour.json " + pine +
                             "/boxes/scene-0001.json " + pine + "/boxes/scene-0002.json " + pine +
                             "/boxes/scene-0003.json";
    const std::string before = MetricsText(server_->metrics_port());
    std::string local, remote;
    ASSERT_EQ(RunCommand(std::string(PALLETCTL_PATH) + " localize --json --local" + args, &local),
              0);
    ASSERT_EQ(RunCommand(std::string(PALLETCTL_PATH) + " localize --json --server " +
                             server_->address() + args,
                         &remote),
              0);
    const std::string after = MetricsText(server_->metrics_port());
    std::istringstream l(local), r(remote);
    int lines = 0;
    for (std::string a, b; std::getline(l, a) && std::getline(r, b); ++lines) {
      EXPECT_EQ(WithoutElapsed(a), WithoutElapsed(b));
      EXPECT_TRUE(b.find("\"vision\":\"applied\"") != std::string::npos ||
                  b.find("\"vision\":\"fallback\"") != std::string::npos)
          << b;
    }
    EXPECT_EQ(lines, 3);
    EXPECT_EQ(MetricSum(after, "palletdock_vision_localizations_total") -
                  MetricSum(before, "palletdock_vision_localizations_total"),
              3.0);
  }

  std::string local, remote;
  ASSERT_EQ(
      RunCommand(std::string(PALLETCTL_PATH) + " plan --json --local --pallet 3,0.5,0.2", &local),
      0);
  ASSERT_EQ(RunCommand(std::string(PALLETCTL_PATH) + " plan --json --server " + server_->address() +
                           " --pallet 3,0.5,0.2",
                       &remote),
            0);
  EXPECT_EQ(local, remote);
  EXPECT_NE(local.find("\"segments\""), std::string::npos);
}

TEST_F(ServerTest, PlanPathReachesTheGoalOrSaysWhyNot) {
  client::PalletdockClient client = Client();
  v1::PlanPathCall call;
  *call.mutable_start() = PostureToProto({0, 0, 0, 0});
  *call.mutable_goal() = PostureToProto({3.0, 0.8, 0.4, 0.0});
  v1::PlanPathReply reply;
  ASSERT_TRUE(client.PlanPath(call, &reply).ok());
  ASSERT_TRUE(reply.feasible()) << reply.reason();
  // Integrating the returned segments independently lands on the goal.
  const Path path = *PathFromProto(reply.path());
  const Posture end = path.End();
  EXPECT_NEAR(end.x, 3.0, 1e-4);
  EXPECT_NEAR(end.y, 0.8, 1e-4);
  EXPECT_NEAR(end.theta, 0.4, 1e-4);
  EXPECT_NEAR(reply.path().samples().rbegin()->speed(), 0.0, 1e-9);
  // Straight sideways: no forward path of bounded curvature gets there.
  *call.mutable_goal() = PostureToProto({0.0, 1.0, 0.0, 0.0});
  ASSERT_TRUE(client.PlanPath(call, &reply).ok());
  EXPECT_FALSE(reply.feasible());
  EXPECT_FALSE(reply.reason().empty());
}

// An infeasible answer names the limit as a gRPC client sets it: the
// request's vehicle field, or else the server's config key (docs/api.md),
// never the core's struct path (limits.max_curvature).
TEST_F(ServerTest, PlanPathNamesTheLimitWhereItWasSet) {
  client::PalletdockClient client = Client();
  v1::PlanPathCall call;
  *call.mutable_start() = PostureToProto({0, 0, 0, 0});
  // A U-turn within 0.42 m: |kappa| reaches about 7.5 1/m (issue 29's example).
  *call.mutable_goal() = PostureToProto({0.3, 0.3, 3.1, 0.0});
  v1::PlanPathReply reply;
  ASSERT_TRUE(client.PlanPath(call, &reply).ok());
  ASSERT_FALSE(reply.feasible());
  EXPECT_NE(reply.reason().find("above the server's planner.max_curvature 3 1/m"),
            std::string::npos)
      << reply.reason();
  EXPECT_EQ(reply.reason().find("limits."), std::string::npos) << reply.reason();

  call.mutable_vehicle()->set_max_curvature(2.0);
  ASSERT_TRUE(client.PlanPath(call, &reply).ok());
  ASSERT_FALSE(reply.feasible());
  EXPECT_NE(reply.reason().find("above the request's vehicle.max_curvature 2 1/m"),
            std::string::npos)
      << reply.reason();

  // A goal curvature beyond the limit is refused before any solving.
  *call.mutable_goal() = PostureToProto({3.0, 0.0, 0.0, 2.5});
  ASSERT_TRUE(client.PlanPath(call, &reply).ok());
  ASSERT_FALSE(reply.feasible());
  EXPECT_EQ(reply.reason(),
            "infeasible: goal.kappa 2.5 1/m exceeds the request's vehicle.max_curvature 2 1/m");

  // The rate limit likewise: a tiny rate allows only near-straight paths.
  call.clear_vehicle();
  call.mutable_vehicle()->set_max_curvature_rate(0.01);
  *call.mutable_goal() = PostureToProto({3.0, 0.8, 0.4, 0.0});
  ASSERT_TRUE(client.PlanPath(call, &reply).ok());
  ASSERT_FALSE(reply.feasible());
  EXPECT_NE(reply.reason().find("the request's vehicle.max_curvature_rate 0.01 1/m^2"),
            std::string::npos)
      << reply.reason();
}

struct BadCall {
  const char* what;
  v1::LocalizeCall call;
  grpc::StatusCode code;
  const char* field;  // the message starts with it
};

TEST_F(ServerTest, EveryKindOfBadLocalizeInputNamesTheField) {
  const v1::LocalizeCall good = CallOf(MakeScenario(3).request);
  std::vector<BadCall> cases;
  auto add = [&](const char* what, grpc::StatusCode code, const char* field, auto mutate) {
    BadCall c{what, good, code, field};
    mutate(c.call);
    cases.push_back(std::move(c));
  };
  const auto kInvalid = grpc::StatusCode::INVALID_ARGUMENT;
  add("no scans", kInvalid, "request.scans",
      [](v1::LocalizeCall& c) { c.mutable_request()->clear_scans(); });
  add("too many scans", kInvalid, "request.scans", [](v1::LocalizeCall& c) {
    while (c.request().scans_size() <= 100)
      *c.mutable_request()->add_scans() = c.request().scans(0);
  });
  add("too many beams", kInvalid, "request.scans[0].ranges", [](v1::LocalizeCall& c) {
    for (int i = 0; i < 10001; ++i) c.mutable_request()->mutable_scans(0)->add_ranges(1.0);
  });
  add("missing geometry", kInvalid, "request.scans[2].angle_min",
      [](v1::LocalizeCall& c) { c.mutable_request()->mutable_scans(2)->clear_angle_min(); });
  add("bad increment", kInvalid, "request.scans[0].angle_increment", [](v1::LocalizeCall& c) {
    c.mutable_request()->mutable_scans(0)->set_angle_increment(-0.1);
  });
  add("scans disagree", kInvalid, "request.scans[1]",
      [](v1::LocalizeCall& c) { c.mutable_request()->mutable_scans(1)->add_ranges(2.0); });
  add("prior without theta", kInvalid, "request.prior.theta",
      [](v1::LocalizeCall& c) { c.mutable_request()->mutable_prior()->clear_theta(); });
  add("prior not finite", kInvalid, "request.prior",
      [](v1::LocalizeCall& c) { c.mutable_request()->mutable_prior()->set_x(NAN); });
  add("search without prior", kInvalid, "request.search",
      [](v1::LocalizeCall& c) { c.mutable_request()->clear_prior(); });
  add("negative radius", kInvalid, "request.search.radius",
      [](v1::LocalizeCall& c) { c.mutable_request()->mutable_search()->set_radius(-1.0); });
  add("unknown model", kInvalid, "request.model",
      [](v1::LocalizeCall& c) { c.mutable_request()->set_model("/etc/passwd"); });
  add("bad inline model", kInvalid, "model_definition.blocks[0].width", [](v1::LocalizeCall& c) {
    c.mutable_request()->clear_model();
    *c.mutable_model_definition() = ModelToProto(*BuiltinModel("euro"));
    c.mutable_model_definition()->mutable_blocks(0)->clear_width();
  });
  add("two models", kInvalid, "request.model", [](v1::LocalizeCall& c) {
    *c.mutable_model_definition() = ModelToProto(*BuiltinModel("euro"));
  });
  add("negative sigma", kInvalid, "range_sigma",
      [](v1::LocalizeCall& c) { c.set_range_sigma(-0.01); });
  add("too few monte carlo samples", kInvalid, "monte_carlo_samples",
      [](v1::LocalizeCall& c) { c.set_monte_carlo_samples(1); });
  add("too many monte carlo samples", kInvalid, "monte_carlo_samples",
      [](v1::LocalizeCall& c) { c.set_monte_carlo_samples(1000000); });
  add("image without calibration", kInvalid, "calibration: missing",
      [](v1::LocalizeCall& c) { c.mutable_image()->set_data("\x89PNG"); });
  add("calibration without image", kInvalid, "image: missing",
      [](v1::LocalizeCall& c) { c.mutable_calibration()->set_image_width(640); });
  add("incomplete calibration", kInvalid, "calibration.", [](v1::LocalizeCall& c) {
    c.mutable_image()->set_data("\x89PNG");
    c.mutable_calibration()->set_image_width(640);
  });
  add("colour model without image", kInvalid, "colour_model: given without image",
      [](v1::LocalizeCall& c) {
        *c.mutable_colour_model() = ColourModelToProto(DefaultPalletColourModel());
      });
  add("singular colour model", kInvalid, "colour_model.pallet[0].covariance: singular",
      [](v1::LocalizeCall& c) {
        c.mutable_image()->set_data("\x89PNG");
        c.mutable_calibration()->set_image_width(640);
        *c.mutable_colour_model() = ColourModelToProto(DefaultPalletColourModel());
        for (int i = 0; i < 4; ++i)
          c.mutable_colour_model()->mutable_pallet(0)->set_covariance(i, 1e-3);
      });
  add("message too large", kInvalid, "request: message of", [](v1::LocalizeCall& c) {
    // 100 scans of 761 beams with intensities: ~1.2 MB, over the suite's
    // 1 MiB limit but within what gRPC lets through to the handler.
    v1::LaserScan scan = c.request().scans(0);
    for (int i = 0; i < scan.ranges_size(); ++i) scan.add_intensities(1.0);
    c.mutable_request()->clear_scans();
    for (int i = 0; i < 100; ++i) *c.mutable_request()->add_scans() = scan;
  });

  client::PalletdockClient client = Client();
  for (const BadCall& c : cases) {
    v1::LocalizeReply reply;
    const grpc::Status status = client.Localize(c.call, &reply);
    EXPECT_EQ(status.error_code(), c.code) << c.what << ": " << status.error_message();
    EXPECT_EQ(status.error_message().rfind(c.field, 0), 0u)
        << c.what << ": '" << status.error_message() << "' should start with " << c.field;
  }
  v1::LocalizeReply reply;
  EXPECT_TRUE(client.Localize(good, &reply).ok());
}

TEST_F(ServerTest, EveryKindOfBadPlanInputNamesTheField) {
  v1::PlanPathCall good;
  *good.mutable_start() = PostureToProto({0, 0, 0, 0});
  *good.mutable_goal() = PostureToProto({3.0, 0.8, 0.4, 0.0});
  struct Case {
    const char* field;
    std::function<void(v1::PlanPathCall&)> mutate;
  };
  const std::vector<Case> cases = {
      {"start", [](v1::PlanPathCall& c) { c.clear_start(); }},
      {"start.kappa", [](v1::PlanPathCall& c) { c.mutable_start()->clear_kappa(); }},
      {"start", [](v1::PlanPathCall& c) { c.mutable_start()->set_y(INFINITY); }},
      {"goal", [](v1::PlanPathCall& c) { c.clear_goal(); }},
      {"goal.theta", [](v1::PlanPathCall& c) { c.mutable_goal()->clear_theta(); }},
      {"pallet.y", [](v1::PlanPathCall& c) { c.mutable_pallet()->set_x(3.0); }},
      {"vehicle.max_speed", [](v1::PlanPathCall& c) { c.mutable_vehicle()->set_max_speed(-1); }},
      {"vehicle.max_curvature",
       [](v1::PlanPathCall& c) { c.mutable_vehicle()->set_max_curvature(NAN); }},
      {"sample_step", [](v1::PlanPathCall& c) { c.set_sample_step(0.0); }},
  };
  client::PalletdockClient client = Client();
  for (const Case& c : cases) {
    v1::PlanPathCall call = good;
    c.mutate(call);
    v1::PlanPathReply reply;
    const grpc::Status status = client.PlanPath(call, &reply);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << c.field;
    EXPECT_EQ(status.error_message().rfind(c.field, 0), 0u)
        << "'" << status.error_message() << "' should start with " << c.field;
  }
}

v1::DockStart GoodStart(const std::string& truck) {
  v1::DockStart start;
  start.set_truck_id(truck);
  *start.mutable_pallet_prior() = PoseToProto({3.0, 0.4, 0.1});
  return start;
}

// Sends `requests` on a fresh Dock stream and returns its final status.
grpc::Status DockWith(client::PalletdockClient& client,
                      const std::vector<v1::DockRequest>& requests) {
  std::unique_ptr<client::DockStream> stream;
  v1::DockResponse first;
  client::BackoffOptions once;
  once.max_attempts = 1;
  if (requests.front().has_start()) {
    const grpc::Status opened = client.OpenDock(requests.front().start(), once, &stream, &first);
    if (!opened.ok()) return opened;
    for (size_t i = 1; i < requests.size(); ++i) stream->Send(requests[i]);
    stream->CloseSend();
    return stream->Finish();
  }
  return grpc::Status(grpc::StatusCode::INTERNAL, "test needs a start first");
}

TEST_F(ServerTest, EveryKindOfBadDockInputNamesTheField) {
  client::PalletdockClient client = Client();
  struct Case {
    const char* field;
    std::function<void(std::vector<v1::DockRequest>&)> mutate;
  };
  const v1::LaserScan scan = ScanToProto(MakeScenario(2).request.scans.front());
  const std::vector<Case> cases = {
      {"start.truck_id", [](auto& r) { r[0].mutable_start()->clear_truck_id(); }},
      {"start.truck_id", [](auto& r) { r[0].mutable_start()->set_truck_id("a b"); }},
      {"start.pallet_prior", [](auto& r) { r[0].mutable_start()->clear_pallet_prior(); }},
      {"start.pallet_prior.x",
       [](auto& r) { r[0].mutable_start()->mutable_pallet_prior()->clear_x(); }},
      {"start.search.radius",
       [](auto& r) { r[0].mutable_start()->mutable_search()->set_radius(0.0); }},
      {"start.vehicle.max_speed",
       [](auto& r) { r[0].mutable_start()->mutable_vehicle()->set_max_speed(0.0); }},
      {"start.vehicle.stopping_lag",
       [](auto& r) { r[0].mutable_start()->mutable_vehicle()->set_stopping_lag(-0.1); }},
      {"start.model", [](auto& r) { r[0].mutable_start()->set_model("nope"); }},
      {"start.sensor_mounting.theta",
       [](auto& r) {
         r[0].mutable_start()->mutable_sensor_mounting()->set_x(0.5);
         r[0].mutable_start()->mutable_sensor_mounting()->set_y(0.0);
       }},
      {"odometry.stamp",
       [](auto& r) {
         *r.emplace_back().mutable_odometry()->mutable_posture() = PostureToProto({});
       }},
      {"odometry.posture.kappa",
       [](auto& r) {
         v1::Odometry* o = r.emplace_back().mutable_odometry();
         o->set_stamp(0.0);
         o->mutable_posture()->set_x(0.0);
         o->mutable_posture()->set_y(0.0);
         o->mutable_posture()->set_theta(0.0);
       }},
      {"odometry.command_delay",
       [](auto& r) {
         v1::Odometry* o = r.emplace_back().mutable_odometry();
         o->set_stamp(0.0);
         *o->mutable_posture() = PostureToProto({});
         o->set_command_delay(std::nan(""));
       }},
      {"scan.range_max",
       [&](auto& r) {
         r.emplace_back().mutable_scan()->CopyFrom(scan);
         r.back().mutable_scan()->clear_range_max();
       }},
      {"scan.ranges: 10762 beams",
       [&](auto& r) {
         r.emplace_back().mutable_scan()->CopyFrom(scan);
         for (int i = 0; i < 10001; ++i) r.back().mutable_scan()->add_ranges(1.0);
       }},
      {"start: sent twice", [](auto& r) { r.push_back(r.front()); }},
  };
  for (const Case& c : cases) {
    std::vector<v1::DockRequest> requests(1);
    *requests[0].mutable_start() = GoodStart("bad-input");
    c.mutate(requests);
    const grpc::Status status = DockWith(client, requests);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT)
        << c.field << ": " << status.error_message();
    EXPECT_EQ(status.error_message().rfind(c.field, 0), 0u)
        << "'" << status.error_message() << "' should start with " << c.field;
  }
}

TEST_F(ServerTest, SimulatedTruckDocksThroughPalletctl) {
  std::string out;
  const int status = RunCommand(std::string(PALLETCTL_PATH) + " dock --simulate --server " +
                                    server_->address() + " --truck cli-truck --seed 3",
                                &out);
  ASSERT_EQ(status, 0) << out;
  EXPECT_NE(out.find("docked"), std::string::npos) << out;
  double longitudinal = 1, lateral = 1, heading_deg = 1;
  const size_t at = out.find("final error:");
  ASSERT_NE(at, std::string::npos);
  ASSERT_EQ(std::sscanf(out.c_str() + at,
                        "final error: longitudinal %lf mm, lateral %lf mm, heading %lf deg",
                        &longitudinal, &lateral, &heading_deg),
            3)
      << out;
  longitudinal /= 1000.0;  // as simulate-dock, dock prints millimetres
  lateral /= 1000.0;
  // The truth is the simulator's, the goal computed from the true pallet.
  // Without --realtime the truck steps as fast as commands come back while
  // re-localizations finish on the server's clock, so under a loaded machine
  // (ctest -j2) the last fix lands later along the path: the along-track
  // stop then scatters more (seen 3.6 cm) than in real time. Lateral and
  // heading, which the fork entry needs most, stay tight.
  EXPECT_LT(std::abs(longitudinal), 0.05);
  EXPECT_LT(std::abs(lateral), 0.02);
  EXPECT_LT(std::abs(heading_deg), 1.0);
}

// The load generator runs its in-process baselines and the server phase and
// reports figures it measured: every call answered, throughputs positive.
TEST_F(ServerTest, BenchReportsInProcessAndServerThroughput) {
  std::string out;
  const int status =
      RunCommand(std::string(PALLETCTL_PATH) + " bench --server " + server_->address() +
                     " --metrics 127.0.0.1:" + std::to_string(server_->metrics_port()) +
                     " --concurrency 2 --duration 1 --rounds 2 --scenes 2 2>/dev/null",
                 &out);
  ASSERT_EQ(status, 0) << out;
  double one = 0, server = 0;
  const size_t at_one = out.find("in-process 1 thread:");
  const size_t at_server = out.find("server 2 callers:");
  ASSERT_NE(at_one, std::string::npos) << out;
  ASSERT_NE(at_server, std::string::npos) << out;
  ASSERT_EQ(std::sscanf(out.c_str() + at_one, "in-process 1 thread: %lf", &one), 1) << out;
  ASSERT_EQ(std::sscanf(out.c_str() + at_server, "server 2 callers: %lf", &server), 1) << out;
  EXPECT_GT(one, 0.0);
  EXPECT_GT(server, 0.0);
  EXPECT_EQ(out.find("errors"), std::string::npos) << out;
  EXPECT_NE(out.find("latency: p50"), std::string::npos) << out;
  // With --metrics: the server's CPU per call, read from its counters, and
  // the in-process CPU per localization it is compared with.
  double server_cpu = 0, in_process_cpu = 0;
  const size_t at_cpu = out.find("server CPU:");
  ASSERT_NE(at_cpu, std::string::npos) << out;
  ASSERT_EQ(std::sscanf(out.c_str() + at_cpu, "server CPU: %lf ms per call (in-process %lf",
                        &server_cpu, &in_process_cpu),
            2)
      << out;
  // A localization of these scenes takes milliseconds either way.
  EXPECT_GT(server_cpu, 0.3);
  EXPECT_LT(server_cpu, 100.0);
  EXPECT_GT(in_process_cpu, 0.3);
  EXPECT_NE(out.find("load generator CPU:"), std::string::npos) << out;
}

TEST_F(ServerTest, TwoTrucksAtOnceDockIndependentlyAndOneStreamPerTruck) {
  client::PalletdockClient client = Client();
  palletctl::SimulatedTruckOptions a, b;
  a.truck_id = "truck-a";
  a.pallet = {3.0, 0.5, 0.2};
  a.seed = 21;
  b.truck_id = "truck-b";
  b.pallet = {2.6, -0.6, -0.25};
  b.vehicle = VehicleKind::kDifferentialDrive;
  b.seed = 22;
  // Half real time keeps both streams open together for seconds.
  a.realtime = b.realtime = true;
  auto run = [&](const palletctl::SimulatedTruckOptions& o) {
    return std::async(std::launch::async,
                      [&client, o] { return palletctl::RunSimulatedTruck(client, o); });
  };
  auto fa = run(a);
  auto fb = run(b);
  // While truck-a docks, a second stream for it is refused.
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  std::unique_ptr<client::DockStream> stream;
  v1::DockResponse first;
  client::BackoffOptions once;
  once.max_attempts = 1;
  const grpc::Status refused = client.OpenDock(GoodStart("truck-a"), once, &stream, &first);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::ALREADY_EXISTS) << refused.error_message();
  EXPECT_NE(refused.error_message().find("truck-a"), std::string::npos);

  for (auto* f : {&fa, &fb}) {
    const palletctl::SimulatedTruckResult r = f->get();
    ASSERT_TRUE(r.status.ok()) << r.status.error_message();
    EXPECT_TRUE(r.docked()) << r.final_state_name() << ": " << r.reason;
    EXPECT_LT(std::abs(r.lateral_error), 0.02);
    EXPECT_LT(std::abs(r.longitudinal_error), 0.03);
    EXPECT_EQ(r.commands_received, r.odometry_sent);
    EXPECT_GT(r.relocalizations_applied, 0);
  }
  // Both sessions ended: the id is free again.
  const grpc::Status reopened = client.OpenDock(GoodStart("truck-a"), once, &stream, &first);
  EXPECT_TRUE(reopened.ok()) << reopened.error_message();
  stream->Cancel();
}

TEST_F(ServerTest, MetricsParseAsPrometheusTextAndCountRequests) {
  const std::string before = MetricsText(server_->metrics_port());
  ASSERT_FALSE(before.empty());
  client::PalletdockClient client = Client();
  v1::LocalizeReply reply;
  ASSERT_TRUE(client.Localize(CallOf(MakeScenario(4).request), &reply).ok());
  v1::LocalizeCall bad;
  ASSERT_EQ(client.Localize(bad, &reply).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  const std::string after = MetricsText(server_->metrics_port());

  const std::vector<std::string> ok = {"rpc=\"Localize\"", "code=\"OK\""};
  const std::vector<std::string> invalid = {"rpc=\"Localize\"", "code=\"INVALID_ARGUMENT\""};
  EXPECT_EQ(MetricSum(after, "palletdock_requests_total", ok) -
                MetricSum(before, "palletdock_requests_total", ok),
            1.0);
  EXPECT_EQ(MetricSum(after, "palletdock_requests_total", invalid) -
                MetricSum(before, "palletdock_requests_total", invalid),
            1.0);
  EXPECT_EQ(MetricSum(after, "palletdock_localizations_total", {"outcome=\"accepted\""}) -
                MetricSum(before, "palletdock_localizations_total", {"outcome=\"accepted\""}),
            1.0);
  EXPECT_EQ(
      MetricSum(after, "palletdock_request_duration_seconds_count", {"rpc=\"Localize\""}) -
          MetricSum(before, "palletdock_request_duration_seconds_count", {"rpc=\"Localize\""}),
      2.0);
  EXPECT_EQ(MetricSum(after, "palletdock_build_info"), 1.0);
  EXPECT_EQ(MetricSum(after, "palletdock_metrics_unknown_total"), 0.0);

  // The standard process metrics, against what the kernel says of the
  // server's process from outside it.
  const double cpu_before = MetricSum(before, "process_cpu_seconds_total");
  const double cpu_after = MetricSum(after, "process_cpu_seconds_total");
  EXPECT_GT(cpu_after, cpu_before);  // a localization ran in between
  std::ifstream status_file("/proc/" + std::to_string(server_->pid()) + "/status");
  double resident_kb = 0.0;
  for (std::string line; std::getline(status_file, line);)
    if (line.rfind("VmRSS:", 0) == 0) resident_kb = std::atof(line.c_str() + 6);
  ASSERT_GT(resident_kb, 0.0);
  const double resident = MetricSum(after, "process_resident_memory_bytes");
  EXPECT_NEAR(resident / (1024.0 * resident_kb), 1.0, 0.25);
  EXPECT_GE(MetricSum(after, "process_open_fds"), 3.0);
  EXPECT_GT(MetricSum(after, "process_max_fds"), MetricSum(after, "process_open_fds"));
  const double now =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  const double started = MetricSum(after, "process_start_time_seconds");
  EXPECT_LT(started, now);
  EXPECT_GT(started, now - 600.0);  // the suite's server, started minutes ago at most

  // A real parser: Prometheus' own promtool (Debian package prometheus).
  const std::string file = (ProcessTempDir() / "palletdock_metrics.txt").string();
  std::ofstream(file) << after;
  std::string out;
  ASSERT_EQ(RunCommand("command -v promtool", &out), 0)
      << "promtool missing: install Debian's prometheus package (deploy/install-deps.sh)";
  EXPECT_EQ(RunCommand("promtool check metrics < " + file + " 2>&1", &out), 0) << out;
}

TEST(ServerLimitsTest, FullQueueIsRefusedAtOnceAndAbandonedWorkIsSkipped) {
  ServerProcess server;
  std::string error;
  // The workers' queue: with expensive_lane.work_units 0 no call goes to
  // the expensive lane (whose queue work_pool_test checks).
  const std::string config = (ProcessTempDir() / "palletdockd_no_expensive_lane.json").string();
  std::ofstream(config) << R"({"expensive_lane": {"work_units": 0}})";
  ASSERT_TRUE(server.Start({"--workers", "1", "--queue-capacity", "1", "--config", config}, &error))
      << error;
  client::PalletdockClient client(server.address());
  ASSERT_TRUE(client.WaitForConnected(5.0));
  const v1::LocalizeCall slow = SlowCall();
  // One runs, one waits, the rest are refused.
  std::vector<std::future<grpc::Status>> calls;
  for (int i = 0; i < 4; ++i) {
    calls.push_back(std::async(std::launch::async, [&] {
      v1::LocalizeReply reply;
      return client.Localize(slow, &reply);
    }));
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  int ok = 0, refused = 0;
  for (auto& c : calls) {
    const grpc::Status s = c.get();
    if (s.ok()) ++ok;
    if (s.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED) {
      ++refused;
      EXPECT_NE(s.error_message().find("queue is full"), std::string::npos);
    }
  }
  EXPECT_EQ(ok, 2);
  EXPECT_EQ(refused, 2);

  // A call whose deadline passes while it waits behind another never runs.
  auto running = std::async(std::launch::async, [&] {
    v1::LocalizeReply reply;
    return client.Localize(slow, &reply);
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  v1::LocalizeReply reply;
  EXPECT_EQ(client.Localize(slow, &reply, 0.1).error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
  EXPECT_TRUE(running.get().ok());
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const std::string metrics = MetricsText(server.metrics_port());
  EXPECT_EQ(MetricSum(metrics, "palletdock_localizations_total"), 3.0);  // 2 + 1, not 4
  EXPECT_EQ(MetricSum(metrics, "palletdock_work_rejected_total"), 2.0);
  EXPECT_EQ(MetricSum(metrics, "palletdock_requests_total", {"code=\"DEADLINE_EXCEEDED\""}), 1.0);
  EXPECT_EQ(server.Stop(SIGTERM, 15.0), 0);
}

TEST(ServerLimitsTest, CancelledCallEndsAtOnce) {
  ServerProcess server;
  std::string error;
  ASSERT_TRUE(server.Start({"--workers", "1"}, &error)) << error;
  client::PalletdockClient client(server.address());
  ASSERT_TRUE(client.WaitForConnected(5.0));
  // Cancel through the raw stub to hold the context.
  auto stub = v1::Palletdock::NewStub(
      grpc::CreateChannel(server.address(), grpc::InsecureChannelCredentials()));
  grpc::ClientContext context;
  v1::LocalizeReply reply;
  std::thread canceller([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    context.TryCancel();
  });
  const auto start = std::chrono::steady_clock::now();
  const grpc::Status status = stub->Localize(&context, SlowCall(), &reply);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  canceller.join();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::CANCELLED);
  // The server logs the cancelled call.
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_NE(server.Log().find("code=CANCELLED"), std::string::npos) << server.Log();
  EXPECT_LT(seconds, 5.0);
  EXPECT_EQ(server.Stop(SIGTERM, 15.0), 0);
}

TEST(ServerShutdownTest, SigtermDrainsInFlightCallsAndStreams) {
  ServerProcess server;
  std::string error;
  ASSERT_TRUE(server.Start({"--drain-seconds", "20"}, &error)) << error;
  client::PalletdockClient client(server.address());
  ASSERT_TRUE(client.WaitForConnected(5.0));
  palletctl::SimulatedTruckOptions truck;
  truck.truck_id = "draining";
  truck.realtime = true;  // a few seconds of stream
  auto docking =
      std::async(std::launch::async, [&] { return palletctl::RunSimulatedTruck(client, truck); });
  auto unary = std::async(std::launch::async, [&] {
    v1::LocalizeReply reply;
    return client.Localize(SlowCall(), &reply);
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  server.Signal(SIGTERM);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  // New calls are no longer taken...
  client::PalletdockClient late(server.address());
  v1::LocalizeReply reply;
  EXPECT_FALSE(late.Localize(CallOf(MakeScenario(1).request), &reply, 2.0).ok());
  // ...but the ones in flight finish.
  EXPECT_TRUE(unary.get().ok());
  const palletctl::SimulatedTruckResult r = docking.get();
  EXPECT_TRUE(r.status.ok()) << r.status.error_message();
  EXPECT_TRUE(r.docked()) << r.final_state_name() << ": " << r.reason;
  EXPECT_EQ(server.Wait(20.0), 0);
  const std::string log = server.Log();
  EXPECT_NE(log.find("event=draining"), std::string::npos);
  EXPECT_NE(log.find("event=stopped"), std::string::npos);
}

}  // namespace
}  // namespace palletdock
