// palletctl simulate-scan run in-process: the files it writes must read back
// as valid requests and hold exactly the scene and scans the core simulator
// gives for the same seed.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "client/palletctl/commands.h"
#include "core/common/random.h"
#include "core/sim/lidar_simulator.h"
#include "core/sim/scene_generator.h"
#include "palletdock/v1/sim.pb.h"
#include "proto/convert/json_io.h"
#include "proto/convert/request_files.h"
#include "tests/support/temp_dir.h"

namespace palletdock {
namespace {

namespace fs = std::filesystem;

class SimulateScanCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // The command creates --out itself (and must not on bad input), so it
    // is a fresh name inside a unique directory.
    parent_ = MakeUniqueTempDir(
        "palletdock_simulate_scan_" +
        std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    dir_ = parent_ / "out";
  }
  void TearDown() override { fs::remove_all(parent_); }

  int Run(std::vector<std::string> args) {
    args.push_back("--out");
    args.push_back(dir_.string());
    return palletctl::RunSimulateScan(args);
  }

  fs::path parent_;
  fs::path dir_;
};

TEST_F(SimulateScanCommandTest, WritesTheGeneratorsSceneAndScansForConsecutiveSeeds) {
  ASSERT_EQ(Run({"--kind", "adjacent", "--seed", "11", "--count", "3", "--scans", "4"}),
            palletctl::kExitOk);
  for (const char* stem : {"scene-0001", "scene-0002", "scene-0003"}) {
    EXPECT_TRUE(fs::exists(dir_ / (std::string(stem) + ".json"))) << stem;
    EXPECT_TRUE(fs::exists(dir_ / (std::string(stem) + ".truth.json"))) << stem;
  }
  EXPECT_FALSE(fs::exists(dir_ / "scene-0004.json"));

  // The second file is seed 12: compare with the core run independently here.
  const GeneratedScene expected = GenerateScene(SceneKind::kAdjacent, 12).value();
  ScannerSpec spec = SickS3000();
  spec.range_sigma = 0.01;
  const std::vector<LaserScan> scans =
      SimulateScans(expected.scene, spec, 4, Rng::Derive(12, 1)).value();

  auto file = ReadLocalizeRequestFile((dir_ / "scene-0002.json").string());
  ASSERT_TRUE(file.ok()) << file.status().ToString();
  EXPECT_EQ(file->model_name, "euro");
  ASSERT_EQ(file->request->scans.size(), 4u);
  for (size_t k = 0; k < 4; ++k) {
    ASSERT_EQ(file->request->scans[k].ranges.size(), 761u);
    EXPECT_EQ(file->request->scans[k].ranges, scans[k].ranges) << "scan " << k;
  }
  ASSERT_TRUE(file->request->prior);
  EXPECT_EQ(file->request->prior->x, expected.prior->x);
  EXPECT_EQ(file->request->prior->theta, expected.prior->theta);
  EXPECT_EQ(file->request->search.radius, expected.search.radius);

  auto text = ReadTextFile((dir_ / "scene-0002.truth.json").string(), kMaxJsonFileBytes);
  ASSERT_TRUE(text.ok());
  v1::SceneTruth truth;
  ASSERT_TRUE(JsonToMessage(*text, &truth).ok());
  EXPECT_EQ(truth.kind(), "adjacent");
  EXPECT_EQ(truth.seed(), 12u);
  EXPECT_EQ(truth.scanner(), "s3000");
  ASSERT_EQ(truth.pallets_size(), 2);
  EXPECT_EQ(truth.pallets(0).x(), expected.target->x);
  EXPECT_EQ(truth.pallets(0).theta(), expected.target->theta);
  EXPECT_EQ(truth.pallets(1).y(), expected.pallets[1].y);
}

TEST_F(SimulateScanCommandTest, OptionsReachTheFiles) {
  ASSERT_EQ(Run({"--kind", "empty", "--seed", "5", "--scans", "2", "--scanner", "oem1000",
                 "--model", "half_euro", "--range-noise", "0", "--no-prior"}),
            palletctl::kExitOk);
  auto file = ReadLocalizeRequestFile((dir_ / "scene-0001.json").string());
  ASSERT_TRUE(file.ok()) << file.status().ToString();
  EXPECT_FALSE(file->request->prior);
  EXPECT_EQ(file->model_name, "half_euro");
  ASSERT_EQ(file->request->scans.size(), 2u);
  EXPECT_EQ(file->request->scans[0].ranges.size(), 2880u);
  auto text = ReadTextFile((dir_ / "scene-0001.truth.json").string(), kMaxJsonFileBytes);
  ASSERT_TRUE(text.ok());
  v1::SceneTruth truth;
  ASSERT_TRUE(JsonToMessage(*text, &truth).ok());
  EXPECT_EQ(truth.pallets_size(), 0);
  EXPECT_EQ(truth.model(), "half_euro");
}

// The truth says what a localizer should answer: a four-way pallet seen
// along its long side is to be entered there, a two-way one is not.
TEST_F(SimulateScanCommandTest, TruthCarriesVerdictEntryFaceAndEntryPose) {
  ASSERT_EQ(Run({"--kind", "long-side", "--seed", "21", "--scans", "1"}), palletctl::kExitOk);
  const GeneratedScene expected = GenerateScene(SceneKind::kLongSide, 21).value();
  ASSERT_TRUE(expected.entry_pose);
  auto text = ReadTextFile((dir_ / "scene-0001.truth.json").string(), kMaxJsonFileBytes);
  ASSERT_TRUE(text.ok());
  v1::SceneTruth truth;
  ASSERT_TRUE(JsonToMessage(*text, &truth).ok()) << *text;
  EXPECT_EQ(truth.kind(), "long-side");
  EXPECT_EQ(truth.verdict(), "pickable");
  EXPECT_EQ(truth.entry_face(), "long");
  EXPECT_EQ(truth.entry_pose().x(), expected.entry_pose->x);
  EXPECT_EQ(truth.entry_pose().theta(), expected.entry_pose->theta);
  ASSERT_EQ(truth.pallets_size(), 1);
  EXPECT_EQ(truth.pallets(0).y(), expected.pallets[0].y);

  fs::remove_all(dir_);
  ASSERT_EQ(Run({"--kind", "closed-side", "--seed", "3", "--scans", "1", "--model", "gma_48x40"}),
            palletctl::kExitOk);
  text = ReadTextFile((dir_ / "scene-0001.truth.json").string(), kMaxJsonFileBytes);
  ASSERT_TRUE(text.ok());
  truth.Clear();
  ASSERT_TRUE(JsonToMessage(*text, &truth).ok()) << *text;
  EXPECT_EQ(truth.verdict(), "no_entry_in_view");
  EXPECT_TRUE(truth.entry_face().empty());
  EXPECT_FALSE(truth.has_entry_pose());
  EXPECT_EQ(truth.pallets_size(), 1);

  fs::remove_all(dir_);
  ASSERT_EQ(Run({"--kind", "corridor-blocked", "--seed", "4", "--scans", "1"}), palletctl::kExitOk);
  text = ReadTextFile((dir_ / "scene-0001.truth.json").string(), kMaxJsonFileBytes);
  ASSERT_TRUE(text.ok());
  truth.Clear();
  ASSERT_TRUE(JsonToMessage(*text, &truth).ok()) << *text;
  EXPECT_EQ(truth.verdict(), "blocked");
  EXPECT_EQ(truth.entry_face(), "short");
  EXPECT_TRUE(truth.has_entry_pose());
}

TEST_F(SimulateScanCommandTest, BadOptionsExitWithBadInput) {
  const std::vector<std::vector<std::string>> cases = {
      {"--kind", "crowded", "--seed", "1"},
      {"--seed", "1"},
      {"--kind", "clean", "--seed", "one"},
      {"--kind", "clean", "--seed", "-1"},
      {"--kind", "clean", "--seed", "1", "--count", "0"},
      {"--kind", "clean", "--seed", "1", "--scans", "1000"},
      {"--kind", "clean", "--seed", "1", "--scanner", "lms100"},
      {"--kind", "clean", "--seed", "1", "--model", "chep"},
      {"--kind", "clean", "--seed", "1", "--range-noise", "-0.01"},
      {"--kind", "clean", "--seed", "1", "--frobnicate"},
      {"--kind", "clean", "--seed", "1", "stray"},
      // A EUR pallet's long sides are entered; a GMA pallet's are not.
      {"--kind", "closed-side", "--seed", "1"},
      {"--kind", "long-side", "--seed", "1", "--model", "gma_48x40"},
  };
  for (const auto& args : cases) {
    EXPECT_EQ(Run(args), palletctl::kExitBadInput) << args[0] << " " << args[1];
  }
  EXPECT_FALSE(fs::exists(dir_));
}

}  // namespace
}  // namespace palletdock
