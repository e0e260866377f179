#include "proto/convert/ros_message_request.h"

#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>

#include <cctype>
#include <set>

#include "proto/convert/json_io.h"

namespace palletdock {
namespace {

using google::protobuf::Struct;
using google::protobuf::Value;

// The keys rosbridge puts around a message.
bool IsEnvelope(const Struct& object) {
  static const std::set<std::string> kKeys = {"op", "topic", "msg", "id", "type"};
  const auto msg = object.fields().find("msg");
  if (msg == object.fields().end() || !msg->second.has_struct_value()) return false;
  for (const auto& [key, value] : object.fields())
    if (kKeys.count(key) == 0) return false;
  return true;
}

// A LaserScan's own fields, and none of a request's.
bool IsLaserScan(const Struct& object) {
  const auto& f = object.fields();
  return f.count("ranges") != 0 && f.count("angle_min") + f.count("angleMin") != 0 &&
         f.count("scans") == 0;
}

}  // namespace

std::optional<RosRequestText> RequestFromRosMessage(std::string_view text) {
  Value root;
  google::protobuf::util::JsonParseOptions options;
  if (!google::protobuf::util::JsonStringToMessage(QuoteNonFiniteNumbers(text), &root, options)
           .ok() ||
      !root.has_struct_value())
    return std::nullopt;
  std::string note;
  std::string kind = "a request with scans in rosbridge envelopes";
  Struct object = root.struct_value();
  if (IsEnvelope(object)) {
    object = Struct(object.fields().at("msg").struct_value());
    note = "a rosbridge envelope ({\"op\": ..., \"msg\": {...}}): its msg is read";
  }
  Struct request;
  if (IsLaserScan(object)) {
    kind = note.empty() ? "a ROS LaserScan message, read as {\"scans\": [it]}"
                        : "a ROS LaserScan message in a rosbridge envelope, read as "
                          "{\"scans\": [its msg]}";
    *(*request.mutable_fields())["scans"]
         .mutable_list_value()
         ->add_values()
         ->mutable_struct_value() = object;
    note += std::string(note.empty() ? "a" : "; it is a") +
            " bare sensor_msgs/LaserScan message, taken as a one-scan request without a prior "
            "(the pallet is detected); write {\"scans\": [SCAN, ...], \"prior\": ...} to give "
            "more scans or a prior";
  } else {
    request = object;
    // A request whose scans are rosbridge envelopes.
    auto scans = request.mutable_fields()->find("scans");
    if (scans != request.mutable_fields()->end() && scans->second.has_list_value()) {
      int unwrapped = 0;
      for (Value& scan : *scans->second.mutable_list_value()->mutable_values()) {
        if (!scan.has_struct_value() || !IsEnvelope(scan.struct_value())) continue;
        const Struct msg = scan.struct_value().fields().at("msg").struct_value();
        *scan.mutable_struct_value() = msg;
        ++unwrapped;
      }
      if (unwrapped > 0)
        note += std::string(note.empty() ? "" : "; ") + std::to_string(unwrapped) +
                " scan(s) in rosbridge envelopes: their msg is read";
    }
    if (note.empty()) return std::nullopt;
  }
  std::string json;
  google::protobuf::util::JsonPrintOptions print;
  print.preserve_proto_field_names = true;
  if (!google::protobuf::util::MessageToJsonString(request, &json, print).ok()) return std::nullopt;
  return RosRequestText{std::move(json), std::move(note), std::move(kind)};
}

std::string YamlHint(std::string_view text) {
  size_t i = 0;
  while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
  if (i == text.size() || text[i] == '{' || text[i] == '[') return "";
  // "header:" or "angle_min: -1.57": a YAML mapping's first key.
  size_t j = i;
  while (j < text.size() && (std::isalnum(static_cast<unsigned char>(text[j])) || text[j] == '_'))
    ++j;
  if (j == i || j >= text.size() || text[j] != ':') return "";
  return "this looks like YAML (ros2 topic echo's output); palletctl reads JSON, e.g. "
         "python3 -c 'import json,sys,yaml; print(json.dumps(yaml.safe_load(sys.stdin)))' "
         "< scan.yaml > scan.json (YAML's .inf becomes Infinity, which is read)";
}

}  // namespace palletdock
