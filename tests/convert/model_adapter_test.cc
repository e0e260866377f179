#include "proto/convert/model_adapter.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/model/builtin_models.h"
#include "proto/convert/json_io.h"
#include "tests/support/temp_dir.h"

namespace palletdock {
namespace {

namespace fs = std::filesystem;

class ModelAdapterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = MakeUniqueTempDir(
        "palletdock_model_adapter_" +
        std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Write(const std::string& name, const std::string& text) {
    const fs::path path = dir_ / name;
    std::ofstream(path) << text;
    return path.string();
  }

  fs::path dir_;
};

TEST_F(ModelAdapterTest, BuiltinModelsRoundTripThroughJsonFiles) {
  for (const std::string& name : BuiltinModelNames()) {
    const StatusOr<PalletModel> model = BuiltinModel(name);
    ASSERT_TRUE(model.ok());
    const std::string path = Write(name + ".json", MessageToJson(ModelToProto(*model)));
    const StatusOr<PalletModel> back = ResolveModel(path);
    ASSERT_TRUE(back.ok()) << back.status().ToString();
    EXPECT_EQ(back->name(), model->name());
    EXPECT_EQ(back->symmetric_half_turn(), model->symmetric_half_turn());
    ASSERT_EQ(back->blocks().size(), model->blocks().size());
    for (size_t i = 0; i < model->blocks().size(); ++i) {
      EXPECT_EQ(back->blocks()[i].x, model->blocks()[i].x);
      EXPECT_EQ(back->blocks()[i].y, model->blocks()[i].y);
      EXPECT_EQ(back->blocks()[i].depth, model->blocks()[i].depth);
      EXPECT_EQ(back->blocks()[i].width, model->blocks()[i].width);
    }
  }
}

TEST_F(ModelAdapterTest, ConventionsExampleFileIsRead) {
  // docs/formats.md's model JSON: one EUR block row, written by hand.
  const std::string path = Write("row.json", R"({"name": "row", "symmetric_half_turn": false,
      "blocks": [{"x": 0.0725, "y": -0.35, "depth": 0.145, "width": 0.100},
                 {"x": 0.0725, "y": 0.0, "depth": 0.145, "width": 0.145},
                 {"x": 0.0725, "y": 0.35, "depth": 0.145, "width": 0.100}]})");
  const StatusOr<PalletModel> model = ResolveModel(path);
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  EXPECT_EQ(model->name(), "row");
  EXPECT_FALSE(model->symmetric_half_turn());
  EXPECT_NEAR(model->Width(), 0.8, 1e-12);  // -0.4 .. 0.4
  EXPECT_NEAR(model->Depth(), 0.145, 1e-12);
}

TEST_F(ModelAdapterTest, UnknownNameListsTheBuiltinModels) {
  const StatusOr<PalletModel> model = ResolveModel("eur0");
  ASSERT_FALSE(model.ok());
  EXPECT_EQ(model.status().code(), StatusCode::kNotFound);
  EXPECT_NE(model.status().message().find("'eur0'"), std::string::npos);
  EXPECT_NE(model.status().message().find("euro, half_euro, gma_48x40"), std::string::npos)
      << model.status().message();
}

TEST_F(ModelAdapterTest, MissingModelFileIsNotFoundNamingIt) {
  const std::string path = (dir_ / "none.json").string();
  const StatusOr<PalletModel> model = ResolveModel(path);
  ASSERT_FALSE(model.ok());
  EXPECT_EQ(model.status().code(), StatusCode::kNotFound);
  EXPECT_EQ(model.status().message().rfind("model file " + path + ": no such file", 0), 0u)
      << model.status().message();
}

TEST_F(ModelAdapterTest, InvalidModelFilesNameFileAndField) {
  struct Case {
    const char* json;
    const char* field;
  };
  const Case cases[] = {
      {R"({"symmetric_half_turn": true, "blocks": [{"x":0.05,"y":0,"depth":0.1,"width":0.1}]})",
       ": name: "},
      {R"({"name": "m", "blocks": [{"x":0.05,"y":0,"depth":0.1,"width":0.1}]})",
       ": symmetric_half_turn: missing"},
      {R"({"name": "m", "symmetric_half_turn": true, "blocks": []})", ": blocks: "},
      {R"({"name": "m", "symmetric_half_turn": true, "blocks": [{"x":0.05,"y":0,"depth":0.1}]})",
       ": blocks[0].width: missing"},
      {R"({"name": "m", "symmetric_half_turn": true,
           "blocks": [{"x":0.05,"y":0,"depth":0.1,"width":0.1},{"x":0.05,"y":0.3,"depth":0.1,"width":-1}]})",
       ": blocks[1].width: "},
      {R"({"name": "m", "symmetric_half_turn": true, "blocks": [{"x":0.05,"y":0,"depth":0.1,"width":0.1,"height":1}]})",
       ": blocks[0].height: unknown field"},
      {R"({"name": "m", "symmetric_half_turn": 2})",
       ": symmetric_half_turn: invalid value 2 (expected true or false)"},
      {R"({"name": "m", )", ": malformed JSON"},
  };
  for (const Case& c : cases) {
    const std::string path = Write("bad.json", c.json);
    const StatusOr<PalletModel> model = ResolveModel(path);
    ASSERT_FALSE(model.ok()) << c.json;
    EXPECT_EQ(model.status().code(), StatusCode::kInvalidArgument) << c.json;
    EXPECT_EQ(model.status().message().rfind(path + c.field, 0), 0u)
        << c.json << " -> " << model.status().message();
  }
}

}  // namespace
}  // namespace palletdock
