#include "client/vda5050/agent.h"

#include <google/protobuf/util/json_util.h>
#include <mqtt/async_client.h>

#include <chrono>
#include <cmath>
#include <cstdio>

namespace palletdock::vda5050 {
namespace {

constexpr std::size_t kMaxErrors = 32;  // the oldest go first

template <typename Message>
std::string ToJson(const Message& message) {
  google::protobuf::util::JsonPrintOptions options;
  options.always_print_primitive_fields = true;  // required fields even when zero
  std::string json;
  (void)google::protobuf::util::MessageToJsonString(message, &json, options);
  return json;
}

template <typename Message>
void FillHeader(Message* m, std::uint32_t header_id, const AgentOptions& o) {
  m->set_header_id(header_id);
  m->set_timestamp(Iso8601Now());
  m->set_version(o.version);
  m->set_manufacturer(o.manufacturer);
  m->set_serial_number(o.serial_number);
}

bool Finished(const ActionState& a) {
  return a.action_status() == "FINISHED" || a.action_status() == "FAILED";
}

// The palletdock model for a pick's loadType (EPAL, a model name, ...).
std::string ModelFor(const std::string& load_type, const std::string& fallback) {
  if (load_type == "EPAL" || load_type == "EUR" || load_type == "euro") return "euro";
  if (load_type == "half_euro" || load_type == "EPAL6" || load_type == "HALF_EPAL")
    return "half_euro";
  if (load_type == "GMA" || load_type == "gma_48x40") return "gma_48x40";
  return fallback;
}

std::string Describe(const Pose2d& p) {
  char buffer[120];
  std::snprintf(buffer, sizeof(buffer), "x %.3f m, y %.3f m, theta %.3f rad", p.x, p.y, p.theta);
  return buffer;
}

}  // namespace

Agent::Agent(AgentOptions options, client::PalletdockClient* palletdock, Vehicle* vehicle)
    : options_(std::move(options)), palletdock_(palletdock), vehicle_(vehicle) {
  identity_ = {options_.manufacturer, options_.serial_number};
  capabilities_.node_actions = {"pick", "detectObject", "finePositioning"};
  capabilities_.instant_actions = {"cancelOrder",  "startPause",   "stopPause",
                                   "stateRequest", "detectObject", "finePositioning"};
}

Agent::~Agent() {
  Stop();
  mqtt_.reset();  // first, while everything its callbacks touch is still there
}

std::string Agent::Topic(const std::string& leaf) const {
  return options_.interface_name + "/" + options_.major_version + "/" + options_.manufacturer +
         "/" + options_.serial_number + "/" + leaf;
}

bool Agent::connected() const { return mqtt_ && mqtt_->is_connected(); }

bool Agent::Start(std::string* error) {
  try {
    mqtt_ = std::make_unique<mqtt::async_client>(
        options_.broker_uri, options_.manufacturer + "-" + options_.serial_number,
        static_cast<mqtt::iclient_persistence*>(nullptr));
  } catch (const std::exception& e) {
    *error = "broker " + options_.broker_uri + ": " + e.what();
    return false;
  }
  mqtt_->set_connected_handler([this](const std::string&) {
    Log("connected to " + options_.broker_uri);
    OnConnected();
  });
  mqtt_->set_connection_lost_handler([this](const std::string& cause) {
    Log("connection to " + options_.broker_uri + " lost" + (cause.empty() ? "" : ": " + cause) +
        "; reconnecting");
  });
  mqtt_->set_message_callback(
      [this](mqtt::const_message_ptr m) { OnMessage(m->get_topic(), m->get_payload_str()); });
  worker_ = std::thread([this] { WorkerLoop(); });
  publisher_ = std::thread([this] { PublisherLoop(); });
  return true;
}

void Agent::Stop() {
  if (stopping_.exchange(true)) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    wake_.notify_all();
  }
  if (worker_.joinable()) worker_.join();
  if (publisher_.joinable()) publisher_.join();
  if (!mqtt_) return;
  if (mqtt_->is_connected()) {
    try {
      const std::string offline = ConnectionJson("OFFLINE", 2 * online_session_ + 1);
      mqtt_->publish(Topic("connection"), offline.data(), offline.size(), 1, true)
          ->wait_for(std::chrono::seconds(2));
      mqtt_->disconnect()->wait_for(std::chrono::seconds(2));
    } catch (const std::exception&) {
    }
  }
  // A connect still under way must not call into an agent being destroyed.
  try {
    mqtt_->disable_callbacks();
  } catch (const std::exception&) {
    // Paho refuses when it has nothing to disable.
  }
}

void Agent::Publish(const std::string& leaf, const std::string& json, int qos, bool retained) {
  if (!mqtt_ || !mqtt_->is_connected()) return;  // state is re-sent on reconnect
  try {
    mqtt_->publish(Topic(leaf), json.data(), json.size(), qos, retained);
  } catch (const std::exception&) {
    // A link that just broke: the next state after the reconnect carries it all.
  }
}

std::string Agent::ConnectionJson(const std::string& state, std::uint32_t header_id) {
  Connection c;
  FillHeader(&c, header_id, options_);
  c.set_connection_state(state);
  return ToJson(c);
}

std::string Agent::FactsheetJson() {
  Factsheet f;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    FillHeader(&f, header_ids_["factsheet"]++, options_);
  }
  TypeSpecification* t = f.mutable_type_specification();
  const TruckDescription& truck = options_.truck;
  t->set_series_name(truck.series_name);
  t->set_series_description("a forklift docking pallets with palletdock");
  t->set_agv_kinematic(truck.agv_kinematic);
  t->set_agv_class("FORKLIFT");
  t->set_max_load_mass(truck.max_load_mass);
  t->add_localization_types("NATURAL");
  t->add_navigation_types("AUTONOMOUS");
  PhysicalParameters* p = f.mutable_physical_parameters();
  p->set_speed_min(truck.speed_min);
  p->set_speed_max(truck.speed_max);
  p->set_acceleration_max(truck.acceleration_max);
  p->set_deceleration_max(truck.deceleration_max);
  p->set_height_max(truck.height_max);
  p->set_width(truck.width);
  p->set_length(truck.length);
  f.mutable_protocol_limits()->mutable_max_string_lens();
  f.mutable_protocol_limits()->mutable_max_array_lens();
  f.mutable_protocol_limits()->mutable_timing()->set_min_order_interval(0.1);
  f.mutable_protocol_limits()->mutable_timing()->set_min_state_interval(0.1);
  f.mutable_protocol_limits()->mutable_timing()->set_default_state_interval(
      options_.state_interval);
  f.mutable_agv_geometry();
  auto add_action = [&](const std::string& type, const std::string& description,
                        std::vector<std::string> scopes,
                        std::vector<std::tuple<std::string, std::string, bool>> parameters,
                        const std::string& result) {
    AgvAction* a = f.mutable_protocol_features()->add_agv_actions();
    a->set_action_type(type);
    a->set_action_description(description);
    for (const std::string& s : scopes) a->add_action_scopes(s);
    for (const auto& [key, kind, optional] : parameters) {
      ParameterSpec* ps = a->add_action_parameters();
      ps->set_key(key);
      ps->set_value_data_type(kind);
      ps->set_is_optional(optional);
    }
    a->set_result_description(result);
  };
  add_action("pick", "localize the pallet ahead, dock into it over palletdock, lift", {"NODE"},
             {{"lhd", "STRING", true},
              {"stationType", "STRING", false},
              {"stationName", "STRING", true},
              {"loadType", "STRING", false},
              {"loadId", "STRING", true},
              {"height", "NUMBER", true},
              {"depth", "NUMBER", true},
              {"side", "STRING", true}},
             "the pallet's pose on the map; the load in state.loads");
  add_action("detectObject", "localize the pallet ahead", {"INSTANT", "NODE"},
             {{"objectType", "STRING", true}}, "the pallet's pose on the map, or why none");
  add_action("finePositioning", "dock to the fork entry of the pallet ahead", {"INSTANT", "NODE"},
             {{"stationType", "STRING", true}, {"stationName", "STRING", true}},
             "the pallet's pose on the map");
  add_action("cancelOrder", "stop and drop the order", {"INSTANT"}, {}, "");
  add_action("startPause", "stand still; a docking restarts after stopPause", {"INSTANT"}, {}, "");
  add_action("stopPause", "resume", {"INSTANT"}, {}, "");
  add_action("stateRequest", "publish the state now", {"INSTANT"}, {}, "");
  LoadSpecification* l = f.mutable_load_specification();
  l->add_load_positions("forks");
  const std::vector<std::tuple<std::string, std::string, double, double>> sets = {
      {"EPAL", "euro", 1.2, 0.8},
      {"HALF_EPAL", "half_euro", 0.8, 0.6},
      {"GMA", "gma_48x40", 1.219, 1.016}};
  for (const auto& [type, model, length, width] : sets) {
    LoadSet* s = l->add_load_sets();
    s->set_set_name(model);
    s->set_load_type(type);
    s->add_load_positions("forks");
    s->mutable_load_dimensions()->set_length(length);
    s->mutable_load_dimensions()->set_width(width);
    s->mutable_load_dimensions()->set_height(0.144);
    s->set_max_load_handling_height(truck.height_max);
    s->set_pick_time(options_.pick_time);
    s->set_description("palletdock model " + model);
  }
  return ToJson(f);
}

void Agent::OnConnected() {
  if (stopping_) return;
  // A clean session each time: subscriptions are made again, and the
  // connection, factsheet and state are sent again (what the master control
  // missed while the broker was away).
  try {
    mqtt_->subscribe(Topic("order"), 1);
    mqtt_->subscribe(Topic("instantActions"), 1);
  } catch (const std::exception&) {
    return;  // the link broke again; the next connect retries
  }
  const std::uint32_t session = connection_session_++;
  online_session_ = session;
  Publish("connection", ConnectionJson("ONLINE", 2 * session), 1, true);
  Publish("factsheet", FactsheetJson(), 1, true);
  PublishState();
}

void Agent::OnMessage(const std::string& topic, const std::string& payload) {
  if (stopping_) return;
  if (topic == Topic("order"))
    HandleOrder(payload);
  else if (topic == Topic("instantActions"))
    HandleInstantActions(payload);
  else
    return;
  PublishState();
}

void Agent::HandleOrder(const std::string& payload) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto report = [&](const Error& e) {
    if (errors_.size() >= kMaxErrors) errors_.erase(errors_.begin());
    errors_.push_back(e);
    if (e.error_type() != "validationError") Log(e.error_type() + ": " + e.error_description());
  };
  Order order;
  std::string problem;
  if (!ParseOrder(payload, &order, &problem)) {
    report(MakeError("validationError", "order: " + problem, {{"topic", "order"}}));
    Log("order rejected: " + problem);
    return;
  }
  const std::vector<Error> errors = ValidateOrder(order, identity_, capabilities_);
  if (!errors.empty()) {
    for (const Error& e : errors) report(e);
    Log("order " + order.order_id() + " rejected: " + errors.front().error_description());
    return;
  }
  const bool active = next_node_ < nodes_.size() || busy_;
  // The last released node of the current order, where an update stitches on.
  const Node* base_end = nullptr;
  for (const Node& n : nodes_)
    if (n.released()) base_end = &n;
  const Node& first = order.nodes(0);
  const bool stitches = base_end != nullptr && first.node_id() == base_end->node_id() &&
                        first.sequence_id() == base_end->sequence_id();
  const std::string refs_id = order.order_id();
  const std::string refs_update = std::to_string(order.order_update_id());
  if (order.order_id() == order_id_ && !order_id_.empty()) {
    if (order.order_update_id() < order_update_id_) {
      report(MakeError("orderUpdateError",
                       "order " + order_id_ + ": orderUpdateId " + refs_update +
                           " is older than the current " + std::to_string(order_update_id_) +
                           "; the current order goes on",
                       {{"orderId", refs_id}, {"orderUpdateId", refs_update}}));
      return;
    }
    if (order.order_update_id() == order_update_id_) return;  // sent twice: ignored
    if (!stitches) {
      report(MakeError("orderUpdateError",
                       "order " + order_id_ + " update " + refs_update + ": its first node " +
                           first.node_id() + " (sequenceId " + std::to_string(first.sequence_id()) +
                           ") is not the last released node of the current order",
                       {{"orderId", refs_id}, {"orderUpdateId", refs_update}}));
      return;
    }
    AcceptOrderLocked(order, true);
  } else if (active) {
    if (!stitches) {
      report(MakeError("orderUpdateError",
                       "order " + refs_id + ": order " + order_id_ +
                           " is still active and the new order does not start at its last "
                           "released node",
                       {{"orderId", refs_id}, {"orderUpdateId", refs_update}}));
      return;
    }
    AcceptOrderLocked(order, true);
  } else {
    AcceptOrderLocked(order, false);
  }
  wake_.notify_all();
}

void Agent::AcceptOrderLocked(const Order& order, bool update) {
  // Errors of the previous order are reported until an order is accepted.
  errors_.clear();
  auto add_actions = [&](const Node& n) {
    for (const Action& a : n.actions()) {
      if (FindActionLocked(a.action_id()) != nullptr) continue;
      ActionState s;
      s.set_action_id(a.action_id());
      s.set_action_type(a.action_type());
      s.set_action_description(a.action_description());
      s.set_action_status("WAITING");
      action_states_.push_back(s);
    }
  };
  if (!update) {
    nodes_.assign(order.nodes().begin(), order.nodes().end());
    edges_.assign(order.edges().begin(), order.edges().end());
    next_node_ = 0;
    std::vector<ActionState> kept;  // instant actions still running
    for (const ActionState& a : action_states_)
      if (!Finished(a)) kept.push_back(a);
    action_states_ = kept;
    for (const Node& n : nodes_) add_actions(n);
  } else {
    std::size_t base_end = 0;
    for (std::size_t i = 0; i < nodes_.size(); ++i)
      if (nodes_[i].released()) base_end = i;
    nodes_.resize(base_end + 1);
    edges_.resize(base_end);
    for (int i = 1; i < order.nodes_size(); ++i) {
      nodes_.push_back(order.nodes(i));
      add_actions(order.nodes(i));
    }
    for (const Edge& e : order.edges()) edges_.push_back(e);
  }
  order_id_ = order.order_id();
  order_update_id_ = order.order_update_id();
  zone_set_id_ = order.zone_set_id();
  Log("order " + order_id_ + " update " + std::to_string(order_update_id_) + " accepted (" +
      std::to_string(order.nodes_size()) + " nodes)");
}

ActionState* Agent::FindActionLocked(const std::string& action_id) {
  for (ActionState& a : action_states_)
    if (a.action_id() == action_id) return &a;
  return nullptr;
}

void Agent::SetActionLocked(const std::string& action_id, const std::string& status,
                            const std::string& description) {
  ActionState* a = FindActionLocked(action_id);
  if (a == nullptr) return;
  a->set_action_status(status);
  if (!description.empty()) a->set_result_description(description);
}

void Agent::HandleInstantActions(const std::string& payload) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto report = [&](const Error& e) {
    if (errors_.size() >= kMaxErrors) errors_.erase(errors_.begin());
    errors_.push_back(e);
  };
  InstantActions message;
  std::string problem;
  if (!ParseInstantActions(payload, &message, &problem)) {
    report(
        MakeError("validationError", "instantActions: " + problem, {{"topic", "instantActions"}}));
    return;
  }
  const std::vector<Error> header = ValidateInstantActionsHeader(message, identity_);
  if (!header.empty()) {
    for (const Error& e : header) report(e);
    return;
  }
  for (const Action& action : message.actions()) {
    if (action.has_action_id() && FindActionLocked(action.action_id()) != nullptr) continue;
    ActionState s;
    s.set_action_id(action.action_id());
    s.set_action_type(action.action_type());
    s.set_action_description(action.action_description());
    Error error;
    if (std::string why = ValidateInstantAction(action, capabilities_, &error); !why.empty()) {
      s.set_action_status("FAILED");
      s.set_result_description(why);
      action_states_.push_back(s);
      report(error);
      continue;
    }
    s.set_action_status("WAITING");
    action_states_.push_back(s);
    InstantLocked(action);
  }
  wake_.notify_all();
}

void Agent::InstantLocked(const Action& action) {
  const std::string& type = action.action_type();
  const std::string& id = action.action_id();
  if (type == "cancelOrder") {
    const bool active = next_node_ < nodes_.size() || busy_;
    if (!active || cancel_requested_) {
      SetActionLocked(id, "FAILED", "no order to cancel");
      if (errors_.size() >= kMaxErrors) errors_.erase(errors_.begin());
      errors_.push_back(MakeError("noOrderToCancel", "cancelOrder: there is no order to cancel",
                                  {{"actionId", id}}));
      return;
    }
    cancel_requested_ = true;
    cancel_action_id_ = id;
    SetActionLocked(id, "RUNNING");
  } else if (type == "startPause") {
    paused_ = true;
    SetActionLocked(id, "RUNNING");
    pause_actions_.push_back(id);  // finished once the truck stands
  } else if (type == "stopPause") {
    paused_ = false;
    SetActionLocked(id, "FINISHED");
  } else if (type == "stateRequest") {
    SetActionLocked(id, "FINISHED");
  } else {
    instant_jobs_.push_back(action);  // detectObject, finePositioning: on the worker
  }
}

Vehicle::Drive Agent::Control(bool order_step) {
  bool changed = false;
  Vehicle::Drive drive = Vehicle::Drive::kGo;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopping_ || cancel_requested_) {
      drive = Vehicle::Drive::kStop;
    } else if (paused_) {
      drive = Vehicle::Drive::kHold;
    }
    if (ActionState* a =
            running_action_id_.empty() ? nullptr : FindActionLocked(running_action_id_)) {
      const std::string want = drive == Vehicle::Drive::kHold ? "PAUSED" : "RUNNING";
      if (drive != Vehicle::Drive::kStop && a->action_status() != want) {
        a->set_action_status(want);
        changed = true;
      }
    }
    const bool moving = std::abs(vehicle_->Speed()) > 1e-3;
    if (order_step && moving != driving_) {
      driving_ = moving;
      changed = true;
    }
  }
  if (changed) PublishState();
  return drive;
}

void Agent::RunAction(const Action& action, bool instant) {
  const std::string id = action.action_id();
  const std::string type = action.action_type();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (cancel_requested_ && !instant) {
      SetActionLocked(id, "FAILED", "cancelled");
      return;
    }
    SetActionLocked(id, "INITIALIZING");
  }
  PublishState();
  const std::string model = ModelFor(StringParameter(action, "loadType"), options_.default_model);
  PalletDockingOptions docking_options = options_.docking;
  docking_options.truck_id = options_.serial_number;
  PalletDocking docking(palletdock_, vehicle_, docking_options);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    running_action_id_ = id;
    SetActionLocked(id, paused_ ? "PAUSED" : "RUNNING");
  }
  PublishState();
  auto control = [this] { return Control(false); };
  const DockingReport report =
      type == "detectObject" ? docking.Detect(model, control) : docking.Dock(model, control);
  ActionOutcome outcome = report.outcome;
  std::string description;
  std::optional<Load> load;
  if (outcome.ok) {
    const std::string where = Describe(report.pallet_on_map) + " on map " + vehicle_->MapId();
    if (type == "pick") {
      double height = 0.0;
      std::string ignored;
      NumberParameter(action, "height", &height, &ignored);
      const std::string lifted = vehicle_->SetForkHeight(height + options_.lift_height);
      if (!lifted.empty()) {
        outcome = {false, "docked, but the lift failed: " + lifted, "vehicleError"};
      } else {
        Load l;
        l.set_load_id(StringParameter(action, "loadId"));
        l.set_load_type(StringParameter(action, "loadType"));
        const std::string lhd = StringParameter(action, "lhd");
        l.set_load_position(lhd.empty() ? "forks" : lhd);
        BoundingBoxReference* b = l.mutable_bounding_box_reference();
        b->set_x(report.pallet_in_vehicle.x);
        b->set_y(report.pallet_in_vehicle.y);
        b->set_z(height + options_.lift_height);
        b->set_theta(report.pallet_in_vehicle.theta);
        load = l;
        description = "picked: pallet at " + where + ", entry face " + report.entry_face;
      }
    } else if (type == "finePositioning") {
      description = "at the fork entry of the pallet at " + where;
    } else {
      description = "pallet at " + where + ", entry face " + report.entry_face;
    }
  }
  Log(type + " " + id + ": " +
      (outcome.ok ? "FINISHED, " + description : "FAILED, " + outcome.result_description));
  {
    std::lock_guard<std::mutex> lock(mutex_);
    running_action_id_.clear();
    if (outcome.ok) {
      SetActionLocked(id, "FINISHED", description);
      if (load) loads_.push_back(*load);
    } else {
      SetActionLocked(id, "FAILED", outcome.result_description);
      if (outcome.error_type != "actionCancelled") {
        if (errors_.size() >= kMaxErrors) errors_.erase(errors_.begin());
        errors_.push_back(MakeError(outcome.error_type, type + ": " + outcome.result_description,
                                    {{"actionId", id}, {"actionType", type}}));
      }
    }
  }
  PublishState();
}

void Agent::RunNode(std::size_t index) {
  Node node;
  double max_speed = 0.0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    node = nodes_[index];
    if (index > 0 && index - 1 < edges_.size() && edges_[index - 1].has_max_speed())
      max_speed = edges_[index - 1].max_speed();
  }
  const NodePosition& p = node.node_position();
  const Pose2d goal{p.x(), p.y(), p.has_theta() ? p.theta() : vehicle_->MapPose().theta};
  const Pose2d here = vehicle_->MapPose();
  const double tolerance =
      p.has_allowed_deviation_x_y() ? std::max(0.01, p.allowed_deviation_x_y()) : 0.25;
  // The first node of an order is where the truck stands, within its
  // deviation; any other is driven to along its edge.
  if (index > 0 || std::hypot(goal.x - here.x, goal.y - here.y) > tolerance) {
    const std::string result = vehicle_->DriveTo(goal, max_speed, [this] { return Control(true); });
    {
      std::lock_guard<std::mutex> lock(mutex_);
      driving_ = false;
      if (!result.empty() && !cancel_requested_) {
        if (errors_.size() >= kMaxErrors) errors_.erase(errors_.begin());
        errors_.push_back(MakeError("navigationError", "to node " + node.node_id() + ": " + result,
                                    {{"nodeId", node.node_id()}}));
        cancel_requested_ = true;  // the order cannot go on: dropped as by cancelOrder
      }
    }
    PublishState();
    if (!result.empty()) return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    last_node_id_ = node.node_id();
    last_node_sequence_id_ = node.sequence_id();
    next_node_ = index + 1;
  }
  PublishState();
  for (const Action& action : node.actions()) RunAction(action, false);
}

void Agent::FinishCancelLocked() {
  for (ActionState& a : action_states_) {
    if (Finished(a) || a.action_id() == cancel_action_id_) continue;
    bool of_order = false;
    for (const Node& n : nodes_)
      for (const Action& na : n.actions())
        if (na.action_id() == a.action_id()) of_order = true;
    if (of_order) {
      a.set_action_status("FAILED");
      a.set_result_description("cancelled");
    }
  }
  nodes_.clear();
  edges_.clear();
  next_node_ = 0;
  if (!cancel_action_id_.empty()) SetActionLocked(cancel_action_id_, "FINISHED");
  cancel_action_id_.clear();
  cancel_requested_ = false;
}

void Agent::WorkerLoop() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stopping_) {
    wake_.wait_for(lock, std::chrono::milliseconds(200), [this] {
      return stopping_ || cancel_requested_ || (!paused_ && !instant_jobs_.empty()) ||
             (!paused_ && next_node_ < nodes_.size() && nodes_[next_node_].released());
    });
    if (stopping_) break;
    if (cancel_requested_) {
      FinishCancelLocked();
      lock.unlock();
      PublishState();
      lock.lock();
      continue;
    }
    if (paused_) continue;
    if (!instant_jobs_.empty()) {
      const Action job = instant_jobs_.front();
      instant_jobs_.pop_front();
      busy_ = true;
      lock.unlock();
      RunAction(job, true);
      lock.lock();
      busy_ = false;
      continue;
    }
    if (next_node_ < nodes_.size() && nodes_[next_node_].released()) {
      const std::size_t index = next_node_;
      busy_ = true;
      lock.unlock();
      RunNode(index);
      lock.lock();
      busy_ = false;
      if (next_node_ == index && !cancel_requested_) next_node_ = index + 1;
    }
  }
}

void Agent::PublisherLoop() {
  auto last_state = std::chrono::steady_clock::now();
  auto last_attempt = std::chrono::steady_clock::time_point{};
  while (!stopping_) {
    const auto now = std::chrono::steady_clock::now();
    if (!mqtt_->is_connected() && now - last_attempt > std::chrono::milliseconds(500)) {
      last_attempt = now;
      mqtt::connect_options connect;
      connect.set_clean_session(true);
      connect.set_keep_alive_interval(
          std::max(1, static_cast<int>(std::lround(options_.keep_alive))));
      connect.set_connect_timeout(2);
      if (!options_.username.empty()) connect.set_user_name(options_.username);
      if (!options_.password.empty()) connect.set_password(options_.password);
      if (!options_.tls_ca_file.empty() || !options_.tls_cert_file.empty()) {
        mqtt::ssl_options ssl;
        if (!options_.tls_ca_file.empty()) ssl.set_trust_store(options_.tls_ca_file);
        if (!options_.tls_cert_file.empty()) ssl.set_key_store(options_.tls_cert_file);
        if (!options_.tls_key_file.empty()) ssl.set_private_key(options_.tls_key_file);
        connect.set_ssl(ssl);
      }
      const std::string will = ConnectionJson("CONNECTIONBROKEN", 2 * connection_session_ + 1);
      connect.set_will(mqtt::will_options(Topic("connection"), will.data(), will.size(), 1, true));
      std::string failure;
      try {
        if (!mqtt_->connect(connect)->wait_for(std::chrono::seconds(3)))
          failure = "no answer within 3 s";
      } catch (const std::exception& e) {
        failure = e.what();  // not up yet, or refused: tried again shortly
      }
      if (!failure.empty() && failure != last_connect_error_)
        Log("broker " + options_.broker_uri + ": cannot connect (" + failure +
            "); retrying every 0.5 s");
      last_connect_error_ = failure;
    }
    bool standing_pauses = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!pause_actions_.empty() && std::abs(vehicle_->Speed()) <= 1e-3) {
        for (const std::string& id : pause_actions_) SetActionLocked(id, "FINISHED");
        pause_actions_.clear();
        standing_pauses = true;
      }
    }
    if (standing_pauses ||
        now - last_state > std::chrono::duration<double>(options_.state_interval)) {
      PublishState();
      last_state = now;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

State Agent::BuildStateLocked() {
  State s;
  FillHeader(&s, header_ids_["state"]++, options_);
  s.set_order_id(order_id_);
  s.set_order_update_id(order_update_id_);
  s.set_zone_set_id(zone_set_id_);
  s.set_last_node_id(last_node_id_);
  s.set_last_node_sequence_id(last_node_sequence_id_);
  for (std::size_t i = next_node_; i < nodes_.size(); ++i) {
    const Node& n = nodes_[i];
    NodeState* ns = s.add_node_states();
    ns->set_node_id(n.node_id());
    ns->set_sequence_id(n.sequence_id());
    ns->set_released(n.released());
    ns->set_node_description(n.node_description());
    if (n.has_node_position()) {
      ns->mutable_node_position()->set_x(n.node_position().x());
      ns->mutable_node_position()->set_y(n.node_position().y());
      ns->mutable_node_position()->set_theta(n.node_position().theta());
      ns->mutable_node_position()->set_map_id(n.node_position().map_id());
    }
  }
  for (std::size_t i = next_node_ == 0 ? 0 : next_node_ - 1; i < edges_.size(); ++i) {
    EdgeState* es = s.add_edge_states();
    es->set_edge_id(edges_[i].edge_id());
    es->set_sequence_id(edges_[i].sequence_id());
    es->set_released(edges_[i].released());
    es->set_edge_description(edges_[i].edge_description());
  }
  const Pose2d pose = vehicle_->MapPose();
  AgvPosition* position = s.mutable_agv_position();
  position->set_x(pose.x);
  position->set_y(pose.y);
  position->set_theta(std::remainder(pose.theta, 2.0 * M_PI));
  position->set_map_id(vehicle_->MapId());
  position->set_position_initialized(true);
  const double speed = vehicle_->Speed();
  s.mutable_velocity()->set_vx(speed);
  for (const Load& l : loads_) *s.add_loads() = l;
  s.set_driving(std::abs(speed) > 1e-3);
  s.set_paused(paused_);
  s.set_new_base_request(false);
  for (const ActionState& a : action_states_) *s.add_action_states() = a;
  s.mutable_battery_state()->set_battery_charge(vehicle_->BatteryCharge());
  s.mutable_battery_state()->set_charging(vehicle_->Charging());
  s.set_operating_mode("AUTOMATIC");
  for (const Error& e : errors_) *s.add_errors() = e;
  s.mutable_safety_state()->set_e_stop("NONE");
  s.mutable_safety_state()->set_field_violation(false);
  return s;
}

State Agent::CurrentState() {
  std::lock_guard<std::mutex> lock(mutex_);
  State s = BuildStateLocked();
  --header_ids_["state"];  // not published: the counter stays
  return s;
}

void Agent::PublishState() {
  if (!mqtt_ || !mqtt_->is_connected()) return;
  std::string json;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    json = ToJson(BuildStateLocked());
    // Published under the lock so that states leave in headerId order.
    Publish("state", json, 0, false);
  }
}

}  // namespace palletdock::vda5050
