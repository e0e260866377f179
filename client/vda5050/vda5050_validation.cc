#include "client/vda5050/vda5050_validation.h"

#include <google/protobuf/util/json_util.h>

#include <cctype>
#include <chrono>
#include <cmath>
#include <ctime>

namespace palletdock::vda5050 {
namespace {

bool IsOneOf(const std::string& value, std::initializer_list<const char*> allowed) {
  for (const char* a : allowed)
    if (value == a) return true;
  return false;
}

// The parser names fields as the .proto does ("(nodes[0].sequence_id)");
// the sender knows them by their JSON names ("sequenceId").
std::string JsonFieldNames(const std::string& message) {
  std::string out;
  bool in_name = false;
  for (std::size_t i = 0; i < message.size(); ++i) {
    const char c = message[i];
    if (c == '(') in_name = true;
    if (c == ')') in_name = false;
    if (in_name && c == '_' && i + 1 < message.size() && std::islower(message[i + 1])) {
      out += static_cast<char>(std::toupper(message[++i]));
      continue;
    }
    out += c;
  }
  return out;
}

template <typename Message>
bool ParseJson(const std::string& json, Message* message, std::string* error) {
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = true;
  const auto status = google::protobuf::util::JsonStringToMessage(json, message, options);
  if (!status.ok()) {
    *error = "not a valid message: " + JsonFieldNames(std::string(status.message()));
    return false;
  }
  return true;
}

// The header's rules, shared by order and instantActions; appends to errors.
template <typename Message>
void CheckHeader(const Message& m, const Identity& identity, const std::string& topic,
                 std::vector<Error>* errors) {
  auto missing = [&](const std::string& field) {
    errors->push_back(MakeError("validationError", topic + ": " + field + " missing",
                                {{"topic", topic}, {"field", field}}));
  };
  if (!m.has_header_id()) missing("headerId");
  if (!m.has_timestamp()) missing("timestamp");
  if (!m.has_version()) missing("version");
  if (!m.has_manufacturer()) missing("manufacturer");
  if (!m.has_serial_number()) missing("serialNumber");
  if (m.has_version() && m.version().rfind("2.", 0) != 0)
    errors->push_back(
        MakeError("validationError",
                  topic + ": version " + m.version() + " is not one this vehicle speaks (2.x)",
                  {{"topic", topic}, {"field", "version"}}));
  if (m.has_serial_number() && m.serial_number() != identity.serial_number)
    errors->push_back(MakeError(
        "validationError",
        topic + ": serialNumber " + m.serial_number() + " is not this vehicle's (" +
            identity.serial_number + ")",
        {{"topic", topic}, {"field", "serialNumber"}, {"serialNumber", m.serial_number()}}));
  if (m.has_manufacturer() && m.manufacturer() != identity.manufacturer)
    errors->push_back(MakeError("validationError",
                                topic + ": manufacturer " + m.manufacturer() +
                                    " is not this vehicle's (" + identity.manufacturer + ")",
                                {{"topic", topic}, {"field", "manufacturer"}}));
}

// One action's schema rules (ids, blockingType, parameter keys); "" when fine.
std::string ActionShapeProblem(const Action& a) {
  if (!a.has_action_type() || a.action_type().empty()) return "actionType missing";
  if (!a.has_action_id() || a.action_id().empty()) return "actionId missing";
  if (!a.has_blocking_type()) return "blockingType missing";
  if (!IsOneOf(a.blocking_type(), {"NONE", "SOFT", "HARD"}))
    return "blockingType " + a.blocking_type() + " is not NONE, SOFT or HARD";
  for (int i = 0; i < a.action_parameters_size(); ++i) {
    if (!a.action_parameters(i).has_key())
      return "actionParameters[" + std::to_string(i) + "].key missing";
    if (!a.action_parameters(i).has_value())
      return "actionParameters[" + std::to_string(i) + "].value missing";
  }
  return "";
}

// Numeric parameters must be numbers.
std::string ParameterProblem(const Action& a) {
  for (const char* key : {"height", "depth"}) {
    double v = 0.0;
    std::string error;
    if (!NumberParameter(a, key, &v, &error) && !error.empty()) return error;
  }
  return "";
}

}  // namespace

Error MakeError(const std::string& type, const std::string& description,
                const std::vector<std::pair<std::string, std::string>>& references,
                const std::string& level) {
  Error e;
  e.set_error_type(type);
  e.set_error_description(description);
  e.set_error_level(level);
  for (const auto& [key, value] : references) {
    ErrorReference* r = e.add_error_references();
    r->set_reference_key(key);
    r->set_reference_value(value);
  }
  return e;
}

bool ParseOrder(const std::string& json, Order* order, std::string* error) {
  return ParseJson(json, order, error);
}

bool ParseInstantActions(const std::string& json, InstantActions* actions, std::string* error) {
  return ParseJson(json, actions, error);
}

std::vector<Error> ValidateOrder(const Order& order, const Identity& identity,
                                 const Capabilities& capabilities) {
  std::vector<Error> errors;
  CheckHeader(order, identity, "order", &errors);
  const std::string id = order.order_id();
  auto invalid = [&](const std::string& what, const std::string& field) {
    errors.push_back(MakeError("validationError", "order " + id + ": " + what,
                               {{"orderId", id}, {"field", field}}));
  };
  if (!order.has_order_id() || id.empty()) invalid("orderId missing", "orderId");
  if (!order.has_order_update_id()) invalid("orderUpdateId missing", "orderUpdateId");
  if (order.nodes_size() == 0) invalid("nodes: empty, an order has at least one node", "nodes");
  if (order.edges_size() != std::max(0, order.nodes_size() - 1))
    invalid("edges: " + std::to_string(order.edges_size()) + " for " +
                std::to_string(order.nodes_size()) + " nodes (one fewer than the nodes)",
            "edges");
  if (!errors.empty()) return errors;
  bool horizon = false;
  for (int i = 0; i < order.nodes_size(); ++i) {
    const Node& n = order.nodes(i);
    const std::string field = "nodes[" + std::to_string(i) + "]";
    if (!n.has_node_id() || n.node_id().empty()) invalid(field + ".nodeId missing", field);
    if (!n.has_sequence_id()) invalid(field + ".sequenceId missing", field);
    if (!n.has_released()) invalid(field + ".released missing", field);
    if (i > 0 && n.sequence_id() != order.nodes(i - 1).sequence_id() + 2)
      invalid(field + ".sequenceId " + std::to_string(n.sequence_id()) +
                  ": node sequence ids go up by 2 (edges take the odd ones between)",
              field + ".sequenceId");
    if (n.released() && horizon)
      invalid(field + ": a released node after a horizon (unreleased) one", field + ".released");
    if (!n.released()) horizon = true;
    if (!n.has_node_position()) {
      errors.push_back(MakeError(
          "orderError",
          "order " + id + ": " + field +
              ".nodePosition missing: " + "this vehicle navigates to node positions",
          {{"orderId", id}, {"nodeId", n.node_id()}, {"field", field + ".nodePosition"}}));
    } else {
      const NodePosition& p = n.node_position();
      if (!p.has_x() || !p.has_y() || !p.has_map_id())
        invalid(field + ".nodePosition: x, y and mapId are required", field + ".nodePosition");
      if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.theta()))
        invalid(field + ".nodePosition: not finite", field + ".nodePosition");
    }
    for (int k = 0; k < n.actions_size(); ++k) {
      const Action& a = n.actions(k);
      const std::string af = field + ".actions[" + std::to_string(k) + "]";
      if (std::string p = ActionShapeProblem(a); !p.empty()) {
        invalid(af + ": " + p, af);
      } else if (!capabilities.node_actions.count(a.action_type())) {
        errors.push_back(MakeError(
            "orderError",
            "order " + id + ": " + af + ": action type " + a.action_type() +
                " is not one this vehicle carries out on nodes",
            {{"orderId", id}, {"actionId", a.action_id()}, {"actionType", a.action_type()}}));
      } else if (std::string q = ParameterProblem(a); !q.empty()) {
        errors.push_back(MakeError("orderError", "order " + id + ": " + af + ": " + q,
                                   {{"orderId", id}, {"actionId", a.action_id()}}));
      }
    }
  }
  horizon = false;
  for (int i = 0; i < order.edges_size(); ++i) {
    const Edge& e = order.edges(i);
    const std::string field = "edges[" + std::to_string(i) + "]";
    const Node& from = order.nodes(i);
    const Node& to = order.nodes(i + 1);
    if (!e.has_edge_id() || e.edge_id().empty()) invalid(field + ".edgeId missing", field);
    if (!e.has_released()) invalid(field + ".released missing", field);
    if (e.sequence_id() != from.sequence_id() + 1)
      invalid(field + ".sequenceId " + std::to_string(e.sequence_id()) +
                  " is not between its nodes' (" + std::to_string(from.sequence_id()) + ", " +
                  std::to_string(to.sequence_id()) + ")",
              field + ".sequenceId");
    if (e.start_node_id() != from.node_id() || e.end_node_id() != to.node_id())
      invalid(field + ": startNodeId/endNodeId " + e.start_node_id() + " -> " + e.end_node_id() +
                  " do not join nodes " + from.node_id() + " -> " + to.node_id(),
              field + ".startNodeId");
    if (e.released() != to.released())
      invalid(field + ".released: an edge is released with its end node", field + ".released");
    if (e.has_max_speed() && !(std::isfinite(e.max_speed()) && e.max_speed() > 0.0))
      invalid(field + ".maxSpeed: must be positive", field + ".maxSpeed");
    for (int k = 0; k < e.actions_size(); ++k) {
      const Action& a = e.actions(k);
      const std::string af = field + ".actions[" + std::to_string(k) + "]";
      if (std::string p = ActionShapeProblem(a); !p.empty())
        invalid(af + ": " + p, af);
      else
        errors.push_back(MakeError(
            "orderError",
            "order " + id + ": " + af + ": action type " + a.action_type() +
                " on an edge: this vehicle carries out actions on nodes only",
            {{"orderId", id}, {"actionId", a.action_id()}, {"actionType", a.action_type()}}));
    }
  }
  if (order.nodes_size() > 0 && !order.nodes(0).released())
    invalid("nodes[0]: the first node must be released", "nodes[0].released");
  return errors;
}

std::vector<Error> ValidateInstantActionsHeader(const InstantActions& message,
                                                const Identity& identity) {
  std::vector<Error> errors;
  CheckHeader(message, identity, "instantActions", &errors);
  return errors;
}

std::string ValidateInstantAction(const Action& action, const Capabilities& capabilities,
                                  Error* error) {
  std::string problem = ActionShapeProblem(action);
  std::string type = "validationError";
  if (problem.empty() && !capabilities.instant_actions.count(action.action_type())) {
    problem = "action type " + action.action_type() + " is not an instant action of this vehicle";
    type = "orderActionError";
  }
  if (problem.empty()) problem = ParameterProblem(action);
  if (!problem.empty())
    *error = MakeError(type, "instantActions: " + problem,
                       {{"actionId", action.action_id()}, {"actionType", action.action_type()}});
  return problem;
}

bool NumberParameter(const Action& action, const std::string& key, double* value,
                     std::string* error) {
  error->clear();
  for (const ActionParameter& p : action.action_parameters()) {
    if (p.key() != key) continue;
    if (p.value().kind_case() == google::protobuf::Value::kNumberValue) {
      *value = p.value().number_value();
      return true;
    }
    *error = "parameter " + key + " of action " + action.action_id() + ": not a number";
    return false;
  }
  return false;
}

std::string StringParameter(const Action& action, const std::string& key) {
  for (const ActionParameter& p : action.action_parameters())
    if (p.key() == key && p.value().kind_case() == google::protobuf::Value::kStringValue)
      return p.value().string_value();
  return "";
}

std::string Iso8601Now() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t seconds = std::chrono::system_clock::to_time_t(now);
  const long millis = static_cast<long>(
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000);
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char buffer[40];
  std::strftime(buffer, sizeof(buffer), "%Y-%m-%dT%H:%M:%S", &utc);
  char out[48];
  std::snprintf(out, sizeof(out), "%s.%03ldZ", buffer, millis);
  return out;
}

}  // namespace palletdock::vda5050
