// A site's own pallet model end to end: the file palletctl model fit writes,
// used by localize --model (here and on a server) and dock --model, and
// palletdockd's site models (--model-file, config key models.files) named in
// calls as built-in models are. The scenes are cast from the model's blocks
// at a known pose, so the truth is known independently of the localizer.
#include <gtest/gtest.h>
#include <signal.h>

#include <cmath>
#include <string>

#include "core/model/builtin_models.h"
#include "palletdock/v1/localize.pb.h"
#include "proto/convert/json_io.h"
#include "proto/convert/model_adapter.h"
#include "proto/convert/request_files.h"
#include "tests/client/palletctl_runner.h"
#include "tests/server/server_process.h"

namespace palletdock {
namespace {

// ISO 1200 x 1000, entered from its 1000 mm face: not built in, and its outer
// blocks stand 0.2 m further out than a euro's.
const std::string kIsoModelFile =
    std::string(PALLETDOCK_SOURCE_DIR) + "/deploy/config/models/iso_1200x1000.json";
constexpr Pose2d kTruth{2.6, -0.15, 0.12};

class PalletctlSiteModelTest : public PalletctlTest {
 protected:
  // A request whose scan sees the ISO pallet at kTruth; the file itself names
  // the default model (euro), as a site's request files do.
  std::string IsoRequest(const std::string& model = "euro",
                         const std::string& name = "iso-scene.json") {
    const StatusOr<PalletModel> iso = ResolveModel(kIsoModelFile);
    EXPECT_TRUE(iso.ok()) << iso.status().message();
    LocalizeRequest request;
    request.scans = {CastScan(iso->SegmentsAt(kTruth), -kPi / 2, DegToRad(0.5), 361)};
    request.prior = Pose2d{kTruth.x - 0.1, kTruth.y + 0.1, kTruth.theta - 0.1};
    return Write(name, LocalizeRequestToJson(request, model));
  }

  // The pose of the one JSON line of `out`, checked against kTruth.
  static void ExpectTruth(const std::string& out) {
    v1::LocalizeResult result;
    ASSERT_TRUE(JsonToMessage(Lines(out).at(0), &result).ok()) << out;
    ASSERT_TRUE(result.accepted()) << out;
    const v1::Pose2D& pose = result.pallets(0).pose();
    EXPECT_LT(std::hypot(pose.x() - kTruth.x, pose.y() - kTruth.y), 0.01) << out;
    EXPECT_LT(std::abs(pose.theta() - kTruth.theta), 0.01) << out;
  }
};

TEST_F(PalletctlSiteModelTest, LocalModelFileOverridesTheRequestsModel) {
  const std::string request = IsoRequest();
  ExpectTruth(
      Palletctl("localize --local --json --model '" + kIsoModelFile + "' '" + request + "'").out);
  // Without --model the file's euro is fitted: the ISO's outer blocks do not
  // fit it, so the answer is not the truth.
  const Outcome euro = Palletctl("localize --local --json '" + request + "'");
  ASSERT_EQ(euro.exit_status, 0) << euro.err;
  v1::LocalizeResult result;
  ASSERT_TRUE(JsonToMessage(Lines(euro.out).at(0), &result).ok()) << euro.out;
  EXPECT_FALSE(result.accepted() && std::abs(result.pallets(0).pose().y() - kTruth.y) < 0.01)
      << euro.out;
}

TEST_F(PalletctlSiteModelTest, ServerSiteModelByNameFromTheConfigFile) {
  const std::string request = IsoRequest();
  // A relative path in the config is taken from the config file's directory.
  std::filesystem::copy_file(kIsoModelFile, dir_ / "site-iso.json");
  const std::string config =
      Write("palletdockd.json", R"({"models": {"files": ["site-iso.json"]}})");
  testing::ServerProcess server;
  std::string error;
  ASSERT_TRUE(server.Start({"--config", config}, &error)) << error;
  const Outcome run = Palletctl("localize --server " + server.address() +
                                " --json --model iso_1200x1000 '" + request + "'");
  ASSERT_EQ(run.exit_status, 0) << run.err;
  ExpectTruth(run.out);
  // The file sent inline answers the same.
  ExpectTruth(Palletctl("localize --server " + server.address() + " --json --model '" +
                        kIsoModelFile + "' '" + request + "'")
                  .out);
  // An unknown name: the server lists the names it has.
  const Outcome unknown =
      Palletctl("localize --server " + server.address() + " --model iso_1200 '" + request + "'");
  EXPECT_EQ(unknown.exit_status, 2);
  EXPECT_NE(unknown.err.find("request.model: 'iso_1200' is not a built-in model (euro"),
            std::string::npos)
      << unknown.err;
  EXPECT_NE(unknown.err.find("nor a site model of this server (iso_1200x1000)"), std::string::npos)
      << unknown.err;
  server.Stop(SIGTERM, 30.0);
}

// The model named inside a request file, not by --model: a file beside the
// request is read and sent inline; a plain name that is neither built in
// nor a file goes to the server by name, for its site models.
TEST_F(PalletctlSiteModelTest, ModelNamedInTheRequestFileReachesTheServer) {
  std::filesystem::copy_file(kIsoModelFile, dir_ / "site-iso.json");
  const std::string by_file = IsoRequest("site-iso.json", "by-file.json");
  const std::string by_name = IsoRequest("iso_1200x1000", "by-name.json");
  const std::string config =
      Write("palletdockd.json", R"({"models": {"files": ["site-iso.json"]}})");
  testing::ServerProcess with_site_models, without;
  std::string error;
  ASSERT_TRUE(with_site_models.Start({"--config", config}, &error)) << error;
  ASSERT_TRUE(without.Start({}, &error)) << error;
  for (testing::ServerProcess* server : {&with_site_models, &without}) {
    const Outcome run =
        Palletctl("localize --server " + server->address() + " --json '" + by_file + "'");
    ASSERT_EQ(run.exit_status, 0) << run.err;
    ExpectTruth(run.out);
  }
  const Outcome named =
      Palletctl("localize --server " + with_site_models.address() + " --json '" + by_name + "'");
  ASSERT_EQ(named.exit_status, 0) << named.err;
  ExpectTruth(named.out);
  // A server without it names the field and what it has.
  const Outcome unknown =
      Palletctl("localize --server " + without.address() + " '" + by_name + "'");
  EXPECT_EQ(unknown.exit_status, 2);
  EXPECT_NE(unknown.err.find(by_name + ": request.model: 'iso_1200x1000' is not a built-in model"),
            std::string::npos)
      << unknown.err;
  EXPECT_NE(unknown.err.find("the server has no site models (models.files)"), std::string::npos)
      << unknown.err;
  // In process, the name is unknown, and the message says where it would be known.
  const Outcome local = Palletctl("localize --local '" + by_name + "'");
  EXPECT_EQ(local.exit_status, 2);
  EXPECT_NE(local.err.find(by_name + ": model: unknown pallet model 'iso_1200x1000'"),
            std::string::npos)
      << local.err;
  EXPECT_NE(local.err.find("known only when the request goes to that server"), std::string::npos)
      << local.err;
  // --plot needs the blocks: a name only the server knows cannot be drawn.
  const Outcome plot = Palletctl("localize --server " + with_site_models.address() + " --plot '" +
                                 (dir_ / "p.png").string() + "' '" + by_name + "'");
  EXPECT_EQ(plot.exit_status, 2);
  EXPECT_NE(plot.err.find(by_name + ": model: 'iso_1200x1000' is not built in nor a model file"),
            std::string::npos)
      << plot.err;
  // --model overrides the file's model: the file's name is not even read.
  const Outcome overridden =
      Palletctl("localize --local --json --model '" + kIsoModelFile + "' '" + by_name + "'");
  ASSERT_EQ(overridden.exit_status, 0) << overridden.err;
  ExpectTruth(overridden.out);
  with_site_models.Stop(SIGTERM, 30.0);
  without.Stop(SIGTERM, 30.0);
}

TEST_F(PalletctlSiteModelTest, ServerWithoutSiteModelsSaysSo) {
  const std::string request = IsoRequest();
  testing::ServerProcess server;
  std::string error;
  ASSERT_TRUE(server.Start({}, &error)) << error;
  const Outcome run = Palletctl("localize --server " + server.address() +
                                " --model iso_1200x1000 '" + request + "'");
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_NE(run.err.find("the server has no site models (models.files)"), std::string::npos)
      << run.err;
  server.Stop(SIGTERM, 30.0);
}

TEST_F(PalletctlSiteModelTest, LocalUnknownModelNameIsBadInput) {
  const std::string request = IsoRequest();
  const Outcome run = Palletctl("localize --local --model iso_1200x1000 '" + request + "'");
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_NE(run.err.find("--model: unknown pallet model 'iso_1200x1000'"), std::string::npos)
      << run.err;
  EXPECT_NE(run.err.find("site model is known with --server only"), std::string::npos) << run.err;
}

TEST_F(PalletctlSiteModelTest, DockWithAModelFileDocks) {
  testing::ServerProcess server;
  std::string error;
  ASSERT_TRUE(server.Start({}, &error)) << error;
  const Outcome run = Palletctl("dock --simulate --server " + server.address() + " --model '" +
                                kIsoModelFile + "'");
  EXPECT_EQ(run.exit_status, 0) << run.out << run.err;
  EXPECT_NE(run.out.find(": docked after"), std::string::npos) << run.out;
  const Outcome bad = Palletctl("dock --simulate --server " + server.address() + " --model iso");
  EXPECT_EQ(bad.exit_status, 2);
  EXPECT_NE(bad.err.find("--model: unknown pallet model 'iso'"), std::string::npos) << bad.err;
  server.Stop(SIGTERM, 30.0);
}

// Site models that a call could not tell apart stop the server at start,
// naming the key and the file.
TEST_F(PalletctlSiteModelTest, SiteModelNamedAsABuiltInOneIsRefused) {
  const std::string euro =
      Write("euro-copy.json", MessageToJson(ModelToProto(*BuiltinModel("euro"))));
  const std::string config =
      Write("palletdockd.json", R"({"models": {"files": ["euro-copy.json"]}})");
  const std::string err = (dir_ / "server.err").string();
  const int status =
      std::system(("'" + std::string(PALLETDOCKD_PATH) + "' --listen 127.0.0.1:0 --config '" +
                   config + "' > /dev/null 2> '" + err + "'")
                      .c_str());
  EXPECT_EQ(WEXITSTATUS(status), 2);
  const std::string text = ReadAll(err);
  EXPECT_NE(text.find("models.files[0]"), std::string::npos) << text;
  EXPECT_NE(text.find("'euro' is a built-in model's name"), std::string::npos) << text;
  (void)euro;
}

}  // namespace
}  // namespace palletdock
