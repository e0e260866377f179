// ModelOfCall and ClientModel: the model a Localize call or a Dock start
// names, against the built-in models and the limits a server sets.
#include "proto/convert/call_model.h"

#include <gtest/gtest.h>

#include "core/model/builtin_models.h"
#include "proto/convert/model_adapter.h"

namespace palletdock {
namespace {

ClientModelLimits Generous() {
  ClientModelLimits limits;
  limits.max_name_length = 128;
  limits.max_blocks = 64;
  limits.max_extent = 3.0;
  limits.max_distance_field_bytes = 8 << 20;
  return limits;
}

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(ModelOfCallTest, NoNameAndNoDefinitionIsTheEuroPallet) {
  const StatusOr<CallModel> model =
      ModelOfCall(std::nullopt, nullptr, Generous(), "request.model", "model_definition");
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  EXPECT_EQ(model->name, "euro");
  EXPECT_FALSE(model->client_model);
  const StatusOr<PalletModel> euro = BuiltinModel("euro");
  ASSERT_TRUE(euro.ok());
  EXPECT_DOUBLE_EQ(model->model->Depth(), euro->Depth());
  EXPECT_DOUBLE_EQ(model->model->Width(), euro->Width());
}

TEST(ModelOfCallTest, EveryBuiltinNameGivesThatModel) {
  for (const std::string& name : BuiltinModelNames()) {
    const StatusOr<CallModel> model =
        ModelOfCall(name, nullptr, Generous(), "start.model", "start.model_definition");
    ASSERT_TRUE(model.ok()) << name << ": " << model.status().ToString();
    EXPECT_EQ(model->name, name);
    EXPECT_EQ(model->model->blocks().size(), BuiltinModel(name)->blocks().size()) << name;
  }
}

TEST(ModelOfCallTest, AnUnknownNameIsRefusedNamingTheFieldAndTheBuiltinModels) {
  const StatusOr<CallModel> model = ModelOfCall(std::string("eur0"), nullptr, Generous(),
                                                "start.model", "start.model_definition");
  ASSERT_FALSE(model.ok());
  EXPECT_EQ(model.status().code(), StatusCode::kInvalidArgument);
  const std::string& message = model.status().message();
  EXPECT_EQ(message.rfind("start.model: 'eur0' is not a built-in model (", 0), 0u) << message;
  for (const std::string& name : BuiltinModelNames()) EXPECT_TRUE(Contains(message, name));
  EXPECT_TRUE(Contains(message, "start.model_definition")) << message;
}

TEST(ModelOfCallTest, ADefinitionIsTheClientsOwnModel) {
  v1::PalletModel definition = ModelToProto(*BuiltinModel("euro"));
  definition.set_name("my_pallet");
  const StatusOr<CallModel> model =
      ModelOfCall(std::nullopt, &definition, Generous(), "request.model", "model_definition");
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  EXPECT_EQ(model->name, "my_pallet");
  EXPECT_TRUE(model->client_model);
  EXPECT_EQ(model->model->blocks().size(), static_cast<size_t>(definition.blocks_size()));
}

TEST(ModelOfCallTest, ANameAndADefinitionTogetherAreRefused) {
  const v1::PalletModel definition = ModelToProto(*BuiltinModel("euro"));
  const StatusOr<CallModel> model = ModelOfCall(std::string("euro"), &definition, Generous(),
                                                "request.model", "model_definition");
  ASSERT_FALSE(model.ok());
  EXPECT_EQ(model.status().message().rfind("request.model: give either", 0), 0u)
      << model.status().message();
}

TEST(ClientModelTest, LimitsAreCheckedAndNamed) {
  const v1::PalletModel euro = ModelToProto(*BuiltinModel("euro"));
  ClientModelLimits few_blocks = Generous();
  few_blocks.max_blocks = euro.blocks_size() - 1;
  StatusOr<std::shared_ptr<const PalletModel>> model =
      ClientModel(euro, few_blocks, "model_definition");
  ASSERT_FALSE(model.ok());
  EXPECT_TRUE(Contains(model.status().message(), "model_definition.blocks: "))
      << model.status().message();
  EXPECT_TRUE(Contains(model.status().message(), "limits.max_model_blocks"));

  ClientModelLimits small = Generous();
  small.max_extent = 0.5;  // the euro pallet is 1.2 x 0.8 m
  model = ClientModel(euro, small, "start.model_definition");
  ASSERT_FALSE(model.ok());
  EXPECT_TRUE(Contains(model.status().message(), "start.model_definition.blocks: the model spans"))
      << model.status().message();

  ClientModelLimits short_names = Generous();
  short_names.max_name_length = 3;
  v1::PalletModel named = euro;
  named.set_name("long name");
  model = ClientModel(named, short_names, "model_definition");
  ASSERT_FALSE(model.ok());
  EXPECT_TRUE(Contains(model.status().message(), "model_definition.name: 9 characters"))
      << model.status().message();

  EXPECT_TRUE(ClientModel(euro, Generous(), "model_definition").ok());
}

}  // namespace
}  // namespace palletdock
