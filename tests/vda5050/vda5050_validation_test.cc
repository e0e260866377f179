// The agent's judgement of incoming messages and of palletdock's answers,
// without a broker: order validation as the specification's 6.6.4 sorts
// errors, and the one mapping of localization verdicts and docking ends to
// VDA results.
#include "client/vda5050/vda5050_validation.h"

#include <gtest/gtest.h>

#include <string>

#include "client/vda5050/pick_outcome.h"
#include "tests/vda5050/spec_rules.h"

namespace palletdock::vda5050 {
namespace {

const Identity kIdentity{"palletdock", "sim-1"};
const Capabilities kCapabilities{{"pick", "detectObject", "finePositioning"}, {"cancelOrder"}};

constexpr char kGoodOrder[] = R"({
  "headerId": 3, "timestamp": "2026-12-22T08:00:00Z", "version": "2.0.0",
  "manufacturer": "palletdock", "serialNumber": "sim-1", "orderId": "o1", "orderUpdateId": 0,
  "nodes": [
    {"nodeId": "a", "sequenceId": 0, "released": true, "actions": [],
     "nodePosition": {"x": 0, "y": 0, "theta": 0, "mapId": "m"}},
    {"nodeId": "b", "sequenceId": 2, "released": true,
     "nodePosition": {"x": 1, "y": 0, "theta": 0, "mapId": "m"},
     "actions": [{"actionType": "pick", "actionId": "p", "blockingType": "HARD",
                  "actionParameters": [{"key": "loadType", "value": "EPAL"},
                                       {"key": "height", "value": 0.1}]}]},
    {"nodeId": "c", "sequenceId": 4, "released": false, "actions": [],
     "nodePosition": {"x": 2, "y": 0, "theta": 0, "mapId": "m"}}],
  "edges": [
    {"edgeId": "ab", "sequenceId": 1, "released": true, "startNodeId": "a", "endNodeId": "b", "actions": []},
    {"edgeId": "bc", "sequenceId": 3, "released": false, "startNodeId": "b", "endNodeId": "c", "actions": []}]
})";

// The errors of kGoodOrder with `from` replaced by `to` (once).
std::vector<Error> ErrorsWith(const std::string& from, const std::string& to) {
  std::string json = kGoodOrder;
  const std::size_t at = json.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  json.replace(at, from.size(), to);
  Order order;
  std::string error;
  if (!ParseOrder(json, &order, &error)) return {MakeError("validationError", error, {})};
  return ValidateOrder(order, kIdentity, kCapabilities);
}

bool Has(const std::vector<Error>& errors, const std::string& type, const std::string& key,
         const std::string& value) {
  for (const Error& e : errors)
    if (e.error_type() == type)
      for (const ErrorReference& r : e.error_references())
        if (r.reference_key() == key && r.reference_value() == value) return true;
  return false;
}

TEST(Vda5050OrderValidation, AWellFormedOrderHasNoErrors) {
  Order order;
  std::string error;
  ASSERT_TRUE(ParseOrder(kGoodOrder, &order, &error)) << error;
  EXPECT_TRUE(ValidateOrder(order, kIdentity, kCapabilities).empty());
}

TEST(Vda5050OrderValidation, MalformedJsonAndWrongTypesNameTheProblem) {
  Order order;
  std::string error;
  EXPECT_FALSE(ParseOrder("{\"nodes\": [", &order, &error));
  EXPECT_FALSE(error.empty());
  EXPECT_FALSE(ParseOrder("[]", &order, &error));
  EXPECT_FALSE(ParseOrder(R"({"orderUpdateId": "many"})", &order, &error));
  EXPECT_NE(error.find("orderUpdateId"), std::string::npos) << error;
}

TEST(Vda5050OrderValidation, MissingRequiredFieldsAreValidationErrors) {
  EXPECT_TRUE(Has(ErrorsWith("\"headerId\": 3, ", ""), "validationError", "field", "headerId"));
  EXPECT_TRUE(Has(ErrorsWith("\"orderId\": \"o1\", ", ""), "validationError", "field", "orderId"));
  EXPECT_TRUE(Has(ErrorsWith("\"timestamp\": \"2026-12-22T08:00:00Z\", ", ""), "validationError",
                  "field", "timestamp"));
  EXPECT_FALSE(ErrorsWith("\"nodeId\": \"c\", ", "").empty());
  EXPECT_FALSE(ErrorsWith("\"mapId\": \"m\"}}]", "\"mapDescription\": \"\"}}]").empty());
}

TEST(Vda5050OrderValidation, AnotherVehiclesOrderIsRefused) {
  EXPECT_TRUE(Has(ErrorsWith("\"serialNumber\": \"sim-1\"", "\"serialNumber\": \"sim-2\""),
                  "validationError", "serialNumber", "sim-2"));
  EXPECT_FALSE(ErrorsWith("\"version\": \"2.0.0\"", "\"version\": \"1.1.0\"").empty());
}

TEST(Vda5050OrderValidation, SequenceIdsEdgesAndReleaseMustChain) {
  EXPECT_FALSE(ErrorsWith("\"sequenceId\": 2,", "\"sequenceId\": 3,").empty());
  EXPECT_FALSE(ErrorsWith("\"startNodeId\": \"b\"", "\"startNodeId\": \"a\"").empty());
  // A released node after a horizon node.
  EXPECT_FALSE(
      ErrorsWith("\"sequenceId\": 4, \"released\": false", "\"sequenceId\": 4, \"released\": true")
          .empty());
  // One edge too few.
  EXPECT_FALSE(ErrorsWith(",\n    {\"edgeId\": \"bc\", \"sequenceId\": 3, \"released\": false, "
                          "\"startNodeId\": \"b\", \"endNodeId\": \"c\", \"actions\": []}",
                          "")
                   .empty());
}

TEST(Vda5050OrderValidation, UnknownActionsAndBadParametersAreOrderErrors) {
  EXPECT_TRUE(Has(ErrorsWith("\"actionType\": \"pick\"", "\"actionType\": \"juggle\""),
                  "orderError", "actionId", "p"));
  EXPECT_TRUE(
      Has(ErrorsWith("\"value\": 0.1", "\"value\": \"high\""), "orderError", "actionId", "p"));
  EXPECT_FALSE(ErrorsWith("\"blockingType\": \"HARD\"", "\"blockingType\": \"VERY\"").empty());
  // NaN, as protobuf's JSON reader accepts it, is not a position.
  EXPECT_FALSE(ErrorsWith("{\"x\": 1,", "{\"x\": \"NaN\",").empty());
}

TEST(Vda5050InstantActionValidation, UnknownTypesAndMalformedActionsAreNamed) {
  Action action;
  action.set_action_type("selfDestruct");
  action.set_action_id("x");
  action.set_blocking_type("NONE");
  Error error;
  EXPECT_FALSE(ValidateInstantAction(action, kCapabilities, &error).empty());
  EXPECT_EQ(error.error_type(), "orderActionError");
  action.set_action_type("cancelOrder");
  EXPECT_TRUE(ValidateInstantAction(action, kCapabilities, &error).empty());
  action.clear_action_id();
  EXPECT_FALSE(ValidateInstantAction(action, kCapabilities, &error).empty());
  EXPECT_EQ(error.error_type(), "validationError");
}

TEST(Vda5050Timestamps, AreIso8601Utc) {
  EXPECT_TRUE(testing::IsIso8601Utc(Iso8601Now())) << Iso8601Now();
  EXPECT_FALSE(testing::IsIso8601Utc("2026-12-22 08:00:00"));
}

v1::LocalizeResult Result(v1::LocalizeVerdict verdict, bool pallet, v1::RejectionCode code) {
  v1::LocalizeResult r;
  r.set_verdict_code(verdict);
  r.set_accepted(verdict == v1::LOCALIZE_VERDICT_PICKABLE);
  if (pallet) r.add_pallets()->mutable_pose()->set_x(3.0);
  if (code != v1::REJECTION_CODE_UNSPECIFIED) {
    r.mutable_best_rejected()->set_code(code);
    r.mutable_best_rejected()->set_reason("something in the corridor 0.3 m out");
  }
  return r;
}

TEST(Vda5050LocalizationOutcome, VerdictsBecomeResults) {
  EXPECT_TRUE(LocalizationOutcome(
                  Result(v1::LOCALIZE_VERDICT_PICKABLE, true, v1::REJECTION_CODE_UNSPECIFIED))
                  .ok);
  const ActionOutcome blocked = LocalizationOutcome(
      Result(v1::LOCALIZE_VERDICT_BLOCKED, false, v1::REJECTION_CODE_APPROACH_BLOCKED));
  EXPECT_FALSE(blocked.ok);
  EXPECT_EQ(blocked.error_type, "palletBlocked");
  EXPECT_NE(blocked.result_description.find("something in the corridor"), std::string::npos);
  // A server that only codes the rejection: still blocked.
  EXPECT_EQ(LocalizationOutcome(Result(v1::LOCALIZE_VERDICT_UNSPECIFIED, false,
                                       v1::REJECTION_CODE_APPROACH_BLOCKED))
                .error_type,
            "palletBlocked");
  EXPECT_EQ(LocalizationOutcome(Result(v1::LOCALIZE_VERDICT_NO_ENTRY_IN_VIEW, false,
                                       v1::REJECTION_CODE_ENTRY_FACE_HIDDEN))
                .error_type,
            "palletEntryNotInView");
  EXPECT_EQ(LocalizationOutcome(
                Result(v1::LOCALIZE_VERDICT_NOTHING_FOUND, false, v1::REJECTION_CODE_UNSPECIFIED))
                .error_type,
            "palletNotFound");
  // An older server: no verdict, judged by `accepted`.
  v1::LocalizeResult old =
      Result(v1::LOCALIZE_VERDICT_UNSPECIFIED, true, v1::REJECTION_CODE_UNSPECIFIED);
  old.set_accepted(true);
  EXPECT_TRUE(LocalizationOutcome(old).ok);
}

TEST(Vda5050DockingEndOutcome, DockedOrAbortedWithTheServersReason) {
  EXPECT_TRUE(DockingEndOutcome(v1::DOCK_STATE_DOCKED, "docked").ok);
  const ActionOutcome aborted = DockingEndOutcome(v1::DOCK_STATE_ABORTED, "lateral error 0.4 m");
  EXPECT_FALSE(aborted.ok);
  EXPECT_EQ(aborted.error_type, "dockingFailed");
  EXPECT_EQ(aborted.result_description, "docking aborted: lateral error 0.4 m");
  EXPECT_FALSE(DockingEndOutcome(v1::DOCK_STATE_FOLLOWING, "").ok);
}

}  // namespace
}  // namespace palletdock::vda5050
