#include "proto/convert/colour_model_adapter.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/support/temp_dir.h"

namespace palletdock {
namespace {

namespace fs = std::filesystem;

class ColourModelAdapterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = MakeUniqueTempDir(
        "palletdock_colour_model_adapter_" +
        std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Write(const std::string& text) {
    const fs::path path = dir_ / "colour.json";
    std::ofstream(path) << text;
    return path.string();
  }

  // The error of reading `text` as a colour model file, "" when it reads.
  std::string ErrorOf(const std::string& text) {
    const StatusOr<ColourModel> model = ReadColourModelFile(Write(text));
    return model.ok() ? "" : model.status().message();
  }

  fs::path dir_;
};

TEST_F(ColourModelAdapterTest, AWrittenModelReadsBackAsTheSameDecision) {
  ColourModel model = DefaultPalletColourModel();
  ColourComponent cardboard;
  cardboard.name = "kraft";
  cardboard.weight = 0.25;
  cardboard.mean = Eigen::Vector2d(0.2, 0.45);
  cardboard.covariance << 0.002, 0.0005, 0.0005, 0.003;
  model.background.push_back(cardboard);
  model.gate = 3.5;
  model.min_log_ratio = 0.5;
  model.white_balance = false;
  const StatusOr<ColourModel> read = ReadColourModelFile(Write(ColourModelToJson(model, "test")));
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  ASSERT_EQ(read->pallet.size(), 1u);
  ASSERT_EQ(read->background.size(), 1u);
  EXPECT_EQ(read->pallet[0].mean, model.pallet[0].mean);
  EXPECT_EQ(read->pallet[0].covariance, model.pallet[0].covariance);
  EXPECT_EQ(read->background[0].name, "kraft");
  EXPECT_EQ(read->background[0].weight, 0.25);
  EXPECT_EQ(read->background[0].covariance, cardboard.covariance);
  EXPECT_EQ(read->gate, 3.5);
  EXPECT_EQ(read->min_log_ratio, 0.5);
  EXPECT_FALSE(read->white_balance);
}

TEST_F(ColourModelAdapterTest, UnsetKeysTakeTheDefaults) {
  const StatusOr<ColourModel> read = ReadColourModelFile(
      Write(R"({"pallet": [{"mean": [0.1, 0.4], "covariance": [0.001, 0, 0, 0.002]}]})"));
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_EQ(read->gate, 3.0);
  EXPECT_TRUE(read->white_balance);
  EXPECT_TRUE(read->background.empty());
  EXPECT_EQ(read->pallet[0].weight, 1.0);
}

TEST_F(ColourModelAdapterTest, BadModelsNameTheFileAndTheField) {
  const std::string file = (dir_ / "colour.json").string();
  struct Case {
    const char* json;
    const char* field;
  } cases[] = {
      {R"({"pallet": [{"mean": [0.1, 0.4], "covariance": [0.001, 0.001, 0.001, 0.001]}]})",
       "pallet[0].covariance: singular"},
      {R"({"pallet": [{"mean": [0.1, 0.4], "covariance": [0, 0, 0, 0]}]})",
       "pallet[0].covariance: singular"},
      {R"({"pallet": [{"mean": [0.1, "NaN"], "covariance": [0.001, 0, 0, 0.002]}]})",
       "pallet[0].mean: must be finite"},
      {R"({"pallet": [{"mean": [0.1, 0.4], "covariance": [NaN, 0, 0, 0.002]}]})",
       "pallet[0].covariance: must be finite"},
      {R"({"pallet": [{"mean": [0.1, 0.4, 0.2], "covariance": [0.001, 0, 0, 0.002]}]})",
       "pallet[0].mean: expected 2 numbers, got 3"},
      {R"({"pallet": [{"mean": [0.1, 0.4], "covariance": [0.001, 0, 0.002]}]})",
       "pallet[0].covariance: expected 4 numbers"},
      {R"({"pallet": [{"mean": [0.1, 0.4], "covariance": [0.001, 0.0005, 0, 0.002]}]})",
       "pallet[0].covariance: must be symmetric"},
      {R"({"pallet": [{"mean": [0.1, 0.4], "covariance": [0.001, 0, 0, 0.002]}],
           "background": [{"mean": [0, 0], "covariance": [1, 0, 0, 1], "weight": -1}]})",
       "background[0].weight: must be positive"},
      {R"({"background": [{"mean": [0, 0], "covariance": [1, 0, 0, 1]}]})",
       "pallet: needs at least one component"},
      {R"({"pallet": [{"mean": [0.1, 0.4], "covariance": [0.001, 0, 0, 0.002]}], "gate": 0})",
       "gate: must be in (0, 100]"},
      {R"({"pallet": [{"mean": [0.1, 0.4], "covariance": [0.001, 0, 0, 0.002]}], "space": "rgb"})",
       "space: 'rgb' is not"},
      {R"({"pallet": [], "colour": 1})", "colour"},
  };
  for (const Case& c : cases) {
    const std::string error = ErrorOf(c.json);
    EXPECT_EQ(error.rfind(file + ": ", 0), 0u) << error;
    EXPECT_NE(error.find(c.field), std::string::npos) << c.field << " not in: " << error;
  }
}

}  // namespace
}  // namespace palletdock
