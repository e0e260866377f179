#include "tests/vda5050/spec_rules.h"

#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>

#include <cmath>
#include <regex>
#include <set>

namespace palletdock::testing {
namespace {

using google::protobuf::Struct;
using google::protobuf::Value;

class Checker {
 public:
  std::vector<std::string> problems;

  void Fail(const std::string& path, const std::string& what) {
    problems.push_back(path + ": " + what);
  }
  const Value* Field(const Struct& s, const std::string& path, const std::string& key,
                     bool required) {
    const auto it = s.fields().find(key);
    if (it == s.fields().end()) {
      if (required) Fail(path + "." + key, "required field missing");
      return nullptr;
    }
    return &it->second;
  }
  void Known(const Struct& s, const std::string& path, const std::set<std::string>& known) {
    for (const auto& [key, value] : s.fields())
      if (!known.count(key)) Fail(path + "." + key, "not a field of the specification");
  }
  const Value* String(const Struct& s, const std::string& path, const std::string& key,
                      bool required) {
    const Value* v = Field(s, path, key, required);
    if (v != nullptr && v->kind_case() != Value::kStringValue) {
      Fail(path + "." + key, "not a string");
      return nullptr;
    }
    return v;
  }
  void Enum(const Struct& s, const std::string& path, const std::string& key, bool required,
            const std::set<std::string>& values) {
    const Value* v = String(s, path, key, required);
    if (v != nullptr && !values.count(v->string_value()))
      Fail(path + "." + key, "\"" + v->string_value() + "\" is not one of the enumeration");
  }
  const Value* Number(const Struct& s, const std::string& path, const std::string& key,
                      bool required) {
    const Value* v = Field(s, path, key, required);
    if (v != nullptr && v->kind_case() != Value::kNumberValue) {
      Fail(path + "." + key, "not a number");
      return nullptr;
    }
    return v;
  }
  void Integer(const Struct& s, const std::string& path, const std::string& key, bool required) {
    const Value* v = Number(s, path, key, required);
    if (v != nullptr && (v->number_value() < 0 || v->number_value() > 4294967295.0 ||
                         std::floor(v->number_value()) != v->number_value()))
      Fail(path + "." + key, "not a uint32");
  }
  void Angle(const Struct& s, const std::string& path, const std::string& key, bool required) {
    const Value* v = Number(s, path, key, required);
    if (v != nullptr && std::abs(v->number_value()) > M_PI + 1e-9)
      Fail(path + "." + key, "outside [-pi, pi]");
  }
  void Bool(const Struct& s, const std::string& path, const std::string& key, bool required) {
    const Value* v = Field(s, path, key, required);
    if (v != nullptr && v->kind_case() != Value::kBoolValue) Fail(path + "." + key, "not a bool");
  }
  const Struct* Object(const Struct& s, const std::string& path, const std::string& key,
                       bool required) {
    const Value* v = Field(s, path, key, required);
    if (v == nullptr) return nullptr;
    if (v->kind_case() != Value::kStructValue) {
      Fail(path + "." + key, "not an object");
      return nullptr;
    }
    return &v->struct_value();
  }
  // Each element of array `key`, which must be objects.
  std::vector<const Struct*> Array(const Struct& s, const std::string& path, const std::string& key,
                                   bool required) {
    std::vector<const Struct*> out;
    const Value* v = Field(s, path, key, required);
    if (v == nullptr) return out;
    if (v->kind_case() != Value::kListValue) {
      Fail(path + "." + key, "not an array");
      return out;
    }
    for (int i = 0; i < v->list_value().values_size(); ++i) {
      const Value& e = v->list_value().values(i);
      if (e.kind_case() != Value::kStructValue)
        Fail(path + "." + key + "[" + std::to_string(i) + "]", "not an object");
      else
        out.push_back(&e.struct_value());
    }
    return out;
  }
  void Header(const Struct& s) {
    Integer(s, "", "headerId", true);
    const Value* t = String(s, "", "timestamp", true);
    if (t != nullptr && !IsIso8601Utc(t->string_value()))
      Fail(".timestamp", "\"" + t->string_value() + "\" is not an ISO 8601 UTC date-time");
    const Value* version = String(s, "", "version", true);
    if (version != nullptr && version->string_value().rfind("2.", 0) != 0)
      Fail(".version", "not a 2.x version");
    String(s, "", "manufacturer", true);
    String(s, "", "serialNumber", true);
  }
};

bool Parse(const std::string& json, Struct* s, Checker* c) {
  if (!google::protobuf::util::JsonStringToMessage(json, s).ok()) {
    c->Fail("", "not a JSON object");
    return false;
  }
  return true;
}

}  // namespace

bool IsIso8601Utc(const std::string& text) {
  static const std::regex pattern(
      R"(^\d{4}-(0[1-9]|1[0-2])-(0[1-9]|[12]\d|3[01])T([01]\d|2[0-3]):[0-5]\d:[0-5]\d(\.\d+)?Z$)");
  return std::regex_match(text, pattern);
}

std::vector<std::string> StateProblems(const std::string& json) {
  Checker c;
  Struct s;
  if (!Parse(json, &s, &c)) return c.problems;
  c.Known(s, "", {"headerId",       "timestamp",
                  "version",        "manufacturer",
                  "serialNumber",   "orderId",
                  "orderUpdateId",  "zoneSetId",
                  "lastNodeId",     "lastNodeSequenceId",
                  "driving",        "paused",
                  "newBaseRequest", "distanceSinceLastNode",
                  "operatingMode",  "nodeStates",
                  "edgeStates",     "agvPosition",
                  "velocity",       "loads",
                  "actionStates",   "batteryState",
                  "errors",         "information",
                  "safetyState"});
  c.Header(s);
  c.String(s, "", "orderId", true);
  c.Integer(s, "", "orderUpdateId", true);
  c.String(s, "", "zoneSetId", false);
  c.String(s, "", "lastNodeId", true);
  c.Integer(s, "", "lastNodeSequenceId", true);
  c.Bool(s, "", "driving", true);
  c.Bool(s, "", "paused", false);
  c.Bool(s, "", "newBaseRequest", false);
  c.Enum(s, "", "operatingMode", true,
         {"AUTOMATIC", "SEMIAUTOMATIC", "MANUAL", "SERVICE", "TEACHIN"});
  for (const Struct* n : c.Array(s, "", "nodeStates", true)) {
    c.Known(*n, ".nodeStates[]",
            {"nodeId", "sequenceId", "nodeDescription", "nodePosition", "released"});
    c.String(*n, ".nodeStates[]", "nodeId", true);
    c.Integer(*n, ".nodeStates[]", "sequenceId", true);
    c.Bool(*n, ".nodeStates[]", "released", true);
    if (const Struct* p = c.Object(*n, ".nodeStates[]", "nodePosition", false)) {
      c.Number(*p, ".nodeStates[].nodePosition", "x", true);
      c.Number(*p, ".nodeStates[].nodePosition", "y", true);
      c.Angle(*p, ".nodeStates[].nodePosition", "theta", true);
      c.String(*p, ".nodeStates[].nodePosition", "mapId", true);
    }
  }
  for (const Struct* e : c.Array(s, "", "edgeStates", true)) {
    c.Known(*e, ".edgeStates[]",
            {"edgeId", "sequenceId", "edgeDescription", "released", "trajectory"});
    c.String(*e, ".edgeStates[]", "edgeId", true);
    c.Integer(*e, ".edgeStates[]", "sequenceId", true);
    c.Bool(*e, ".edgeStates[]", "released", true);
  }
  if (const Struct* p = c.Object(s, "", "agvPosition", false)) {
    c.Known(*p, ".agvPosition",
            {"x", "y", "theta", "mapId", "mapDescription", "positionInitialized",
             "localizationScore", "deviationRange"});
    c.Number(*p, ".agvPosition", "x", true);
    c.Number(*p, ".agvPosition", "y", true);
    c.Angle(*p, ".agvPosition", "theta", true);
    c.String(*p, ".agvPosition", "mapId", true);
    c.Bool(*p, ".agvPosition", "positionInitialized", true);
  }
  if (const Struct* v = c.Object(s, "", "velocity", false)) {
    c.Known(*v, ".velocity", {"vx", "vy", "omega"});
  }
  for (const Struct* l : c.Array(s, "", "loads", false)) {
    c.Known(
        *l, ".loads[]",
        {"loadId", "loadType", "loadPosition", "boundingBoxReference", "loadDimensions", "weight"});
    if (const Struct* b = c.Object(*l, ".loads[]", "boundingBoxReference", false)) {
      c.Number(*b, ".loads[].boundingBoxReference", "x", true);
      c.Number(*b, ".loads[].boundingBoxReference", "y", true);
      c.Number(*b, ".loads[].boundingBoxReference", "z", true);
    }
    if (const Struct* d = c.Object(*l, ".loads[]", "loadDimensions", false)) {
      c.Number(*d, ".loads[].loadDimensions", "length", true);
      c.Number(*d, ".loads[].loadDimensions", "width", true);
    }
  }
  for (const Struct* a : c.Array(s, "", "actionStates", true)) {
    c.Known(*a, ".actionStates[]",
            {"actionId", "actionType", "actionDescription", "actionStatus", "resultDescription"});
    c.String(*a, ".actionStates[]", "actionId", true);
    // The specification's text lists PAUSED among the states (its 2.0.0
    // schema file omits it).
    c.Enum(*a, ".actionStates[]", "actionStatus", true,
           {"WAITING", "INITIALIZING", "RUNNING", "PAUSED", "FINISHED", "FAILED"});
  }
  if (const Struct* b = c.Object(s, "", "batteryState", true)) {
    c.Number(*b, ".batteryState", "batteryCharge", true);
    c.Bool(*b, ".batteryState", "charging", true);
  }
  for (const Struct* e : c.Array(s, "", "errors", true)) {
    c.Known(*e, ".errors[]", {"errorType", "errorReferences", "errorDescription", "errorLevel"});
    c.String(*e, ".errors[]", "errorType", true);
    c.Enum(*e, ".errors[]", "errorLevel", true, {"WARNING", "FATAL"});
    for (const Struct* r : c.Array(*e, ".errors[]", "errorReferences", false)) {
      c.String(*r, ".errors[].errorReferences[]", "referenceKey", true);
      c.String(*r, ".errors[].errorReferences[]", "referenceValue", true);
    }
  }
  for (const Struct* i : c.Array(s, "", "information", false)) {
    c.String(*i, ".information[]", "infoType", true);
    c.Enum(*i, ".information[]", "infoLevel", true, {"INFO", "DEBUG"});
  }
  if (const Struct* safety = c.Object(s, "", "safetyState", true)) {
    c.Enum(*safety, ".safetyState", "eStop", true, {"AUTOACK", "MANUAL", "REMOTE", "NONE"});
    c.Bool(*safety, ".safetyState", "fieldViolation", true);
  }
  return c.problems;
}

std::vector<std::string> ConnectionProblems(const std::string& json) {
  Checker c;
  Struct s;
  if (!Parse(json, &s, &c)) return c.problems;
  c.Known(s, "",
          {"headerId", "timestamp", "version", "manufacturer", "serialNumber", "connectionState"});
  c.Header(s);
  c.Enum(s, "", "connectionState", true, {"ONLINE", "OFFLINE", "CONNECTIONBROKEN"});
  return c.problems;
}

std::vector<std::string> FactsheetProblems(const std::string& json) {
  Checker c;
  Struct s;
  if (!Parse(json, &s, &c)) return c.problems;
  c.Header(s);
  if (const Struct* t = c.Object(s, "", "typeSpecification", true)) {
    c.String(*t, ".typeSpecification", "seriesName", true);
    c.Enum(*t, ".typeSpecification", "agvKinematic", true, {"DIFF", "OMNI", "THREEWHEEL"});
    c.Enum(*t, ".typeSpecification", "agvClass", true,
           {"FORKLIFT", "CONVEYOR", "TUGGER", "CARRIER"});
    c.Number(*t, ".typeSpecification", "maxLoadMass", true);
    c.Field(*t, ".typeSpecification", "localizationTypes", true);
    c.Field(*t, ".typeSpecification", "navigationTypes", true);
  }
  if (const Struct* p = c.Object(s, "", "physicalParameters", true)) {
    for (const char* key : {"speedMin", "speedMax", "accelerationMax", "decelerationMax",
                            "heightMax", "width", "length"})
      c.Number(*p, ".physicalParameters", key, true);
  }
  if (const Struct* l = c.Object(s, "", "protocolLimits", true)) {
    c.Object(*l, ".protocolLimits", "maxStringLens", true);
    c.Object(*l, ".protocolLimits", "maxArrayLens", true);
    if (const Struct* t = c.Object(*l, ".protocolLimits", "timing", true)) {
      c.Number(*t, ".protocolLimits.timing", "minOrderInterval", true);
      c.Number(*t, ".protocolLimits.timing", "minStateInterval", true);
    }
  }
  if (const Struct* f = c.Object(s, "", "protocolFeatures", true)) {
    c.Field(*f, ".protocolFeatures", "optionalParameters", true);
    for (const Struct* a : c.Array(*f, ".protocolFeatures", "agvActions", true)) {
      c.String(*a, ".protocolFeatures.agvActions[]", "actionType", true);
      c.Field(*a, ".protocolFeatures.agvActions[]", "actionScopes", true);
      for (const Struct* p :
           c.Array(*a, ".protocolFeatures.agvActions[]", "actionParameters", false)) {
        c.String(*p, ".protocolFeatures.agvActions[].actionParameters[]", "key", true);
        c.Enum(*p, ".protocolFeatures.agvActions[].actionParameters[]", "valueDataType", true,
               {"BOOL", "NUMBER", "INTEGER", "FLOAT", "STRING", "OBJECT", "ARRAY"});
      }
    }
  }
  c.Object(s, "", "agvGeometry", true);
  if (const Struct* l = c.Object(s, "", "loadSpecification", true)) {
    for (const Struct* set : c.Array(*l, ".loadSpecification", "loadSets", false)) {
      c.String(*set, ".loadSpecification.loadSets[]", "setName", true);
      c.String(*set, ".loadSpecification.loadSets[]", "loadType", true);
    }
  }
  return c.problems;
}

}  // namespace palletdock::testing
