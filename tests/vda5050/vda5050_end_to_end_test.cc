// The VDA 5050 agent end to end: a real mosquitto broker and a real
// palletdockd started by the test, the agent with the simulated forklift in
// process, and a scripted master control on the broker sending orders and
// instant actions and reading every state, connection and factsheet the
// vehicle publishes. Each docking's final pose is judged against the
// simulator's true pallet; every message against the specification's rules
// (spec_rules.h).
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "client/lib/palletdock_client.h"
#include "client/vda5050/agent.h"
#include "client/vda5050/simulated_vehicle.h"
#include "core/geometry/angle.h"
#include "core/model/builtin_models.h"
#include "core/model/fork_openings.h"
#include "core/planning/docking_goal.h"
#include "tests/server/server_process.h"
#include "tests/vda5050/master_control.h"
#include "tests/vda5050/mosquitto_process.h"
#include "tests/vda5050/spec_rules.h"

namespace palletdock {
namespace {

using testing::MasterControl;
using testing::MosquittoProcess;
using testing::ServerProcess;

// docs/accuracy.md's docking bars: the final pose against the docking goal.
constexpr double kMaxLongitudinal = 0.010;  // m
constexpr double kMaxLateral = 0.005;       // m
const double kMaxHeading = DegToRad(0.3);

constexpr char kSerial[] = "sim-1";
constexpr char kPrefix[] = "uagv/v2/palletdock/sim-1";

vda5050::State ParseState(const std::string& json) {
  vda5050::State state;
  // Strict: a field the specification does not name fails the parse.
  EXPECT_TRUE(google::protobuf::util::JsonStringToMessage(json, &state).ok()) << json;
  return state;
}

std::string StatusOf(const vda5050::State& state, const std::string& action_id) {
  for (const auto& a : state.action_states())
    if (a.action_id() == action_id) return a.action_status();
  return "";
}

const vda5050::ActionState* ActionOf(const vda5050::State& state, const std::string& action_id) {
  for (const auto& a : state.action_states())
    if (a.action_id() == action_id) return &a;
  return nullptr;
}

bool HasError(const vda5050::State& state, const std::string& type, const std::string& key = "",
              const std::string& value = "") {
  for (const auto& e : state.errors()) {
    if (e.error_type() != type) continue;
    if (key.empty()) return true;
    for (const auto& r : e.error_references())
      if (r.reference_key() == key && r.reference_value() == value) return true;
  }
  return false;
}

std::string Header(int header_id, const std::string& serial = kSerial) {
  return "\"headerId\": " + std::to_string(header_id) +
         ", \"timestamp\": \"2026-12-22T08:00:00.000Z\", \"version\": \"2.0.0\", "
         "\"manufacturer\": \"palletdock\", \"serialNumber\": \"" +
         serial + "\"";
}

std::string PickAction(const std::string& id) {
  return "{\"actionType\": \"pick\", \"actionId\": \"" + id +
         "\", \"blockingType\": \"HARD\", \"actionParameters\": ["
         "{\"key\": \"stationType\", \"value\": \"floor\"},"
         "{\"key\": \"loadType\", \"value\": \"EPAL\"},"
         "{\"key\": \"loadId\", \"value\": \"LOAD-7\"},"
         "{\"key\": \"height\", \"value\": 0.0}]}";
}

struct NodeSpec {
  std::string id;
  int sequence = 0;
  bool released = true;
  Pose2d position;
  std::string actions;  // JSON array items, comma separated
};

// An order as a master control writes it; edges join consecutive nodes.
std::string OrderJson(int header_id, const std::string& order_id, int update_id,
                      const std::vector<NodeSpec>& nodes, const std::string& serial = kSerial) {
  std::string json = "{" + Header(header_id, serial) + ", \"orderId\": \"" + order_id +
                     "\", \"orderUpdateId\": " + std::to_string(update_id) + ", \"nodes\": [";
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const NodeSpec& n = nodes[i];
    char position[200];
    std::snprintf(position, sizeof(position),
                  "{\"x\": %.4f, \"y\": %.4f, \"theta\": %.4f, \"allowedDeviationXY\": 0.1, "
                  "\"mapId\": \"sim\"}",
                  n.position.x, n.position.y, n.position.theta);
    json += std::string(i ? ", " : "") + "{\"nodeId\": \"" + n.id +
            "\", \"sequenceId\": " + std::to_string(n.sequence) +
            ", \"released\": " + (n.released ? "true" : "false") +
            ", \"nodePosition\": " + position + ", \"actions\": [" + n.actions + "]}";
  }
  json += "], \"edges\": [";
  for (std::size_t i = 1; i < nodes.size(); ++i) {
    json += std::string(i > 1 ? ", " : "") + "{\"edgeId\": \"e" + std::to_string(i) +
            "\", \"sequenceId\": " + std::to_string(nodes[i - 1].sequence + 1) +
            ", \"released\": " + (nodes[i].released ? "true" : "false") + ", \"startNodeId\": \"" +
            nodes[i - 1].id + "\", \"endNodeId\": \"" + nodes[i].id + "\", \"actions\": []}";
  }
  return json + "]}";
}

std::string InstantJson(int header_id, const std::string& type, const std::string& id,
                        const std::string& parameters = "") {
  return "{" + Header(header_id) + ", \"actions\": [{\"actionType\": \"" + type +
         "\", \"actionId\": \"" + id + "\", \"blockingType\": \"NONE\", \"actionParameters\": [" +
         parameters + "]}]}";
}

class Vda5050EndToEndTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string error;
    ASSERT_TRUE(broker_.Start(&error)) << error;
    ASSERT_TRUE(server_.Start({}, &error)) << error;
    palletdock_ = std::make_unique<client::PalletdockClient>(server_.address());
    ASSERT_TRUE(master_.Connect(broker_.uri(), kPrefix, &error)) << error;
  }

  // The truck at the map origin looking along x; a EUR pallet at `pallet`.
  void StartAgent(const Pose2d& pallet, const std::vector<SceneBox>& boxes = {},
                  double time_scale = 5.0) {
    pallet_ = pallet;
    vda5050::SimulatedVehicleOptions sim;
    sim.scene.pallets.push_back({*BuiltinModel("euro"), pallet});
    sim.scene.boxes = boxes;
    sim.time_scale = time_scale;
    sim.seed = 11;
    StatusOr<std::unique_ptr<vda5050::SimulatedVehicle>> vehicle =
        vda5050::SimulatedVehicle::Create(sim);
    ASSERT_TRUE(vehicle.ok()) << vehicle.status().message();
    vehicle_ = std::move(vehicle).value();
    vda5050::AgentOptions options;
    options.broker_uri = broker_.uri();
    options.serial_number = kSerial;
    options.state_interval = 1.0;
    agent_ = std::make_unique<vda5050::Agent>(options, palletdock_.get(), vehicle_.get());
    std::string error;
    ASSERT_TRUE(agent_->Start(&error)) << error;
    ASSERT_GE(
        master_.WaitFor(
            "connection",
            [](const std::string& j) { return j.find("\"ONLINE\"") != std::string::npos; }, 10.0),
        0)
        << "the agent did not come online";
  }

  // The first state after message `from` whose action `id` has one of `statuses`.
  int WaitForAction(const std::string& id, const std::vector<std::string>& statuses, double seconds,
                    std::size_t from = 0) {
    return master_.WaitFor(
        "state",
        [&](const std::string& json) {
          const std::string status = StatusOf(ParseState(json), id);
          for (const std::string& s : statuses)
            if (status == s) return true;
          return false;
        },
        seconds, from);
  }

  vda5050::State StateAt(int index) { return ParseState(master_.Messages().at(index).payload); }

  // The truck's true final pose against the docking goal of the true pallet.
  Pose2d DockingError() const {
    const StatusOr<DockingGoal> goal = ComputeDockingGoal(pallet_, DockingGoalOptions{});
    EXPECT_TRUE(goal.ok());
    return Compose(goal->entry.pose().Inverse(), vehicle_->Truth().pose());
  }

  void ExpectDockedWithinBars() {
    const Pose2d e = DockingError();
    std::printf("docking error: longitudinal %+.1f mm, lateral %+.1f mm, heading %+.3f deg\n",
                1e3 * e.x, 1e3 * e.y, RadToDeg(e.theta));
    EXPECT_LE(std::abs(e.x), kMaxLongitudinal) << "longitudinal " << e.x;
    EXPECT_LE(std::abs(e.y), kMaxLateral) << "lateral " << e.y;
    EXPECT_LE(std::abs(e.theta), kMaxHeading) << "heading " << RadToDeg(e.theta) << " deg";
  }

  // Every message published so far obeys the specification's rules, and
  // each topic's headerId increases.
  void ExpectMessagesFollowTheSpecification() {
    std::map<std::string, double> last_header;
    int states = 0;
    for (const MasterControl::Message& m : master_.Messages()) {
      std::vector<std::string> problems;
      if (m.leaf == "state") {
        problems = testing::StateProblems(m.payload);
        ++states;
      } else if (m.leaf == "connection") {
        problems = testing::ConnectionProblems(m.payload);
      } else if (m.leaf == "factsheet") {
        problems = testing::FactsheetProblems(m.payload);
      } else {
        continue;  // what the master control sent itself
      }
      for (const std::string& p : problems) ADD_FAILURE() << m.leaf << p << "\n" << m.payload;
      google::protobuf::Struct s;
      ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(m.payload, &s).ok());
      const double id = s.fields().at("headerId").number_value();
      // A retained message may repeat one already seen (after a resubscribe).
      if (last_header.count(m.leaf) && !m.retained) {
        EXPECT_GT(id, last_header[m.leaf]) << m.leaf << " headerId did not increase";
      }
      if (!m.retained) last_header[m.leaf] = id;
    }
    EXPECT_GT(states, 0);
  }

  // The pick's statuses in order of the states, repeats removed.
  std::vector<std::string> StatusHistory(const std::string& id) {
    std::vector<std::string> history;
    for (const MasterControl::Message& m : master_.Messages()) {
      if (m.leaf != "state") continue;
      const std::string s = StatusOf(ParseState(m.payload), id);
      if (!s.empty() && (history.empty() || history.back() != s)) history.push_back(s);
    }
    return history;
  }

  // Declared in the order that tears down right: the agent before its
  // vehicle and server, the broker last.
  MosquittoProcess broker_;
  ServerProcess server_;
  std::unique_ptr<client::PalletdockClient> palletdock_;
  std::unique_ptr<vda5050::SimulatedVehicle> vehicle_;
  std::unique_ptr<vda5050::Agent> agent_;
  MasterControl master_;
  Pose2d pallet_;
};

TEST_F(Vda5050EndToEndTest, PickAtTheSecondNodeDocksAndReportsTheLoad) {
  StartAgent({4.3, 0.25, 0.08});
  const Pose2d n2{1.0, 0.05, 0.0};
  ASSERT_TRUE(master_.Send("order", OrderJson(1, "order-1", 0,
                                              {{"n1", 0, true, {0, 0, 0}, ""},
                                               {"n2", 2, true, n2, PickAction("pick-1")}})));
  const int done = WaitForAction("pick-1", {"FINISHED", "FAILED"}, 60.0);
  ASSERT_GE(done, 0) << "the pick did not end";
  const vda5050::State state = StateAt(done);
  const vda5050::ActionState* pick = ActionOf(state, "pick-1");
  ASSERT_NE(pick, nullptr);
  EXPECT_EQ(pick->action_status(), "FINISHED") << pick->result_description();
  EXPECT_EQ(StatusHistory("pick-1"),
            (std::vector<std::string>{"WAITING", "INITIALIZING", "RUNNING", "FINISHED"}));
  EXPECT_EQ(state.last_node_id(), "n2");
  EXPECT_EQ(state.last_node_sequence_id(), 2u);
  EXPECT_EQ(state.node_states_size(), 0);
  EXPECT_EQ(state.edge_states_size(), 0);
  EXPECT_TRUE(state.errors().empty());
  ExpectDockedWithinBars();
  // The load, and where it sits on the forks: the true pallet seen from the
  // truck's true pose.
  ASSERT_EQ(state.loads_size(), 1);
  EXPECT_EQ(state.loads(0).load_id(), "LOAD-7");
  EXPECT_EQ(state.loads(0).load_type(), "EPAL");
  const Pose2d on_forks = Compose(vehicle_->Truth().pose().Inverse(), pallet_);
  EXPECT_NEAR(state.loads(0).bounding_box_reference().x(), on_forks.x, 0.02);
  EXPECT_NEAR(state.loads(0).bounding_box_reference().y(), on_forks.y, 0.02);
  EXPECT_NEAR(state.loads(0).bounding_box_reference().theta(), on_forks.theta, DegToRad(1.0));
  EXPECT_NEAR(vehicle_->ForkHeight(), 0.1, 1e-9);  // lifted
  // The truck passed n2 before the pick began.
  const int initializing = WaitForAction("pick-1", {"INITIALIZING"}, 0.0);
  ASSERT_GE(initializing, 0);
  const vda5050::State at_start = StateAt(initializing);
  EXPECT_EQ(at_start.last_node_id(), "n2");
  EXPECT_NEAR(at_start.agv_position().x(), n2.x, 0.1);
  EXPECT_NEAR(at_start.agv_position().y(), n2.y, 0.1);
  // While it drove the edge, the state said so.
  bool drove = false;
  for (const MasterControl::Message& m : master_.Messages())
    if (m.leaf == "state" && ParseState(m.payload).driving()) drove = true;
  EXPECT_TRUE(drove);
  // The factsheet states the pick and its load sets.
  const int factsheet = master_.WaitFor(
      "factsheet",
      [](const std::string& j) {
        return j.find("\"pick\"") != std::string::npos &&
               j.find("\"pickTime\"") != std::string::npos;
      },
      1.0);
  EXPECT_GE(factsheet, 0);
  ExpectMessagesFollowTheSpecification();
}

TEST_F(Vda5050EndToEndTest, BlockedPalletFailsThePickWithItsReason) {
  const Pose2d pallet{3.3, 0.1, -0.05};
  const PalletModel euro = *BuiltinModel("euro");
  const std::optional<ForkOpenings> openings = ForkOpeningsOf(euro);
  ASSERT_TRUE(openings.has_value());
  // A box in the approach corridor in front of the left fork opening (as the
  // simulator's `blocked` scenes place them).
  SceneBox box;
  box.pose = Compose(pallet, {euro.min_x() - 0.25, 0.5 * (openings->max_y + 0.1), 0.0});
  box.size_x = 0.15;
  box.size_y = 0.15;
  StartAgent(pallet, {box});
  ASSERT_TRUE(master_.Send(
      "order", OrderJson(1, "order-b", 0, {{"n1", 0, true, {0, 0, 0}, PickAction("pick-b")}})));
  const int done = WaitForAction("pick-b", {"FINISHED", "FAILED"}, 40.0);
  ASSERT_GE(done, 0);
  const vda5050::State state = StateAt(done);
  const vda5050::ActionState* pick = ActionOf(state, "pick-b");
  ASSERT_NE(pick, nullptr);
  EXPECT_EQ(pick->action_status(), "FAILED");
  std::printf("blocked pick: %s\n", pick->result_description().c_str());
  // The localizer's reason, in words, whichever verdict names it.
  EXPECT_GT(pick->result_description().size(), 20u) << pick->result_description();
  EXPECT_NE(pick->result_description(), "cancelled");
  bool error_for_pick = false;
  for (const auto& e : state.errors())
    for (const auto& r : e.error_references())
      if (r.reference_key() == "actionId" && r.reference_value() == "pick-b") {
        error_for_pick = true;
        EXPECT_EQ(e.error_level(), "WARNING");
        EXPECT_NE(e.error_description().find(pick->result_description()), std::string::npos);
      }
  EXPECT_TRUE(error_for_pick) << "no error entry references the failed pick";
  EXPECT_TRUE(state.loads().empty());
  // It never drove towards the pallet.
  EXPECT_LT(std::hypot(vehicle_->Truth().x, vehicle_->Truth().y), 0.05);
  ExpectMessagesFollowTheSpecification();
}

TEST_F(Vda5050EndToEndTest, CancelOrderMidDockingStopsTheTruck) {
  StartAgent({3.6, -0.2, 0.1});
  ASSERT_TRUE(master_.Send(
      "order", OrderJson(1, "order-c", 0, {{"n1", 0, true, {0, 0, 0}, PickAction("pick-c")}})));
  // Docking: the pick runs and the truck moves.
  const int moving = master_.WaitFor(
      "state",
      [](const std::string& j) {
        const vda5050::State s = ParseState(j);
        return StatusOf(s, "pick-c") == "RUNNING" && s.driving();
      },
      30.0);
  ASSERT_GE(moving, 0) << "the docking did not start moving";
  ASSERT_TRUE(master_.Send("instantActions", InstantJson(2, "cancelOrder", "cancel-c")));
  const int cancelled = WaitForAction("pick-c", {"FINISHED", "FAILED"}, 20.0, moving);
  ASSERT_GE(cancelled, 0);
  EXPECT_EQ(ActionOf(StateAt(cancelled), "pick-c")->action_status(), "FAILED");
  EXPECT_EQ(ActionOf(StateAt(cancelled), "pick-c")->result_description(), "cancelled");
  const int finished = WaitForAction("cancel-c", {"FINISHED"}, 10.0, moving);
  ASSERT_GE(finished, 0);
  const vda5050::State after = StateAt(finished);
  EXPECT_TRUE(after.node_states().empty());
  EXPECT_TRUE(after.loads().empty());
  // The truck stands, short of the pallet, and stays there.
  EXPECT_LT(std::abs(vehicle_->Speed()), 1e-3);
  const Posture stop = vehicle_->Truth();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_LT(std::hypot(vehicle_->Truth().x - stop.x, vehicle_->Truth().y - stop.y), 1e-3);
  EXPECT_GT(std::abs(DockingError().x), 0.2) << "it docked anyway";
  ExpectMessagesFollowTheSpecification();
}

TEST_F(Vda5050EndToEndTest, PauseMidDockingStandsThenResumesToTheDock) {
  StartAgent({3.6, 0.2, -0.08});
  ASSERT_TRUE(master_.Send(
      "order", OrderJson(1, "order-p", 0, {{"n1", 0, true, {0, 0, 0}, PickAction("pick-p")}})));
  const int moving = master_.WaitFor(
      "state",
      [](const std::string& j) {
        const vda5050::State s = ParseState(j);
        return StatusOf(s, "pick-p") == "RUNNING" && s.driving();
      },
      30.0);
  ASSERT_GE(moving, 0);
  ASSERT_TRUE(master_.Send("instantActions", InstantJson(2, "startPause", "pause-1")));
  const int paused = WaitForAction("pause-1", {"FINISHED"}, 10.0, moving);
  ASSERT_GE(paused, 0);
  const vda5050::State p = StateAt(paused);
  EXPECT_TRUE(p.paused());
  EXPECT_EQ(StatusOf(p, "pick-p"), "PAUSED");
  EXPECT_FALSE(p.driving());
  const Posture stand = vehicle_->Truth();
  std::this_thread::sleep_for(std::chrono::milliseconds(800));
  EXPECT_LT(std::hypot(vehicle_->Truth().x - stand.x, vehicle_->Truth().y - stand.y), 1e-3)
      << "moved while paused";
  ASSERT_TRUE(master_.Send("instantActions", InstantJson(3, "stopPause", "resume-1")));
  const int done = WaitForAction("pick-p", {"FINISHED", "FAILED"}, 60.0, paused);
  ASSERT_GE(done, 0);
  EXPECT_EQ(StatusOf(StateAt(done), "pick-p"), "FINISHED")
      << ActionOf(StateAt(done), "pick-p")->result_description();
  EXPECT_FALSE(StateAt(done).paused());
  ExpectDockedWithinBars();
  ExpectMessagesFollowTheSpecification();
}

TEST_F(Vda5050EndToEndTest, BrokerRestartedMidOrderTheOrderCompletes) {
  // Slower truck time, so that the broker is down while the truck docks.
  StartAgent({4.0, -0.15, 0.05}, {}, 2.0);
  ASSERT_TRUE(
      master_.Send("order", OrderJson(1, "order-r", 0,
                                      {{"n1", 0, true, {0, 0, 0}, ""},
                                       {"n2", 2, true, {0.8, 0, 0}, PickAction("pick-r")}})));
  const int running = WaitForAction("pick-r", {"RUNNING"}, 40.0);
  ASSERT_GE(running, 0);
  EXPECT_GT(std::abs(DockingError().x), 0.3) << "docked before the broker went away";
  std::string error;
  ASSERT_TRUE(broker_.Restart(&error)) << error;
  const std::size_t restarted = master_.Messages().size();
  // Online again, and the state re-sent without being asked.
  EXPECT_GE(master_.WaitFor(
                "connection",
                [](const std::string& j) { return j.find("\"ONLINE\"") != std::string::npos; },
                20.0, restarted),
            0);
  const int done = WaitForAction("pick-r", {"FINISHED", "FAILED"}, 60.0, restarted);
  ASSERT_GE(done, 0) << "no state with the pick's end after the broker came back";
  EXPECT_EQ(StatusOf(StateAt(done), "pick-r"), "FINISHED");
  EXPECT_EQ(StateAt(done).loads_size(), 1);
  ExpectDockedWithinBars();
  ExpectMessagesFollowTheSpecification();
}

TEST_F(Vda5050EndToEndTest, OrderUpdateReleasesTheHorizonAndAStaleUpdateIsRejected) {
  StartAgent({4.2, 0.0, 0.0});
  const Pose2d n2{0.8, 0.0, 0.0};
  // n2 in the horizon: the truck waits at n1.
  ASSERT_TRUE(master_.Send("order", OrderJson(1, "order-u", 0,
                                              {{"n1", 0, true, {0, 0, 0}, ""},
                                               {"n2", 2, false, n2, PickAction("pick-u")}})));
  const int waiting = master_.WaitFor(
      "state",
      [](const std::string& j) {
        const vda5050::State s = ParseState(j);
        return s.order_id() == "order-u" && s.last_node_id() == "n1";
      },
      10.0);
  ASSERT_GE(waiting, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  EXPECT_LT(std::hypot(vehicle_->Truth().x, vehicle_->Truth().y), 0.01) << "drove into the horizon";
  vda5050::State s = agent_->CurrentState();
  ASSERT_EQ(s.node_states_size(), 1);
  EXPECT_EQ(s.node_states(0).node_id(), "n2");
  EXPECT_FALSE(s.node_states(0).released());
  EXPECT_EQ(StatusOf(s, "pick-u"), "WAITING");
  // The update stitches on n1 and releases n2.
  ASSERT_TRUE(master_.Send("order", OrderJson(2, "order-u", 1,
                                              {{"n1", 0, true, {0, 0, 0}, ""},
                                               {"n2", 2, true, n2, PickAction("pick-u")}})));
  const int done = WaitForAction("pick-u", {"FINISHED", "FAILED"}, 60.0);
  ASSERT_GE(done, 0);
  EXPECT_EQ(StatusOf(StateAt(done), "pick-u"), "FINISHED");
  EXPECT_EQ(StateAt(done).order_update_id(), 1u);
  ExpectDockedWithinBars();
  // The old update again: rejected with orderUpdateError, the order stays.
  const std::size_t before = master_.Messages().size();
  ASSERT_TRUE(master_.Send("order", OrderJson(3, "order-u", 0,
                                              {{"n1", 0, true, {0, 0, 0}, ""},
                                               {"n2", 2, false, n2, PickAction("pick-u")}})));
  const int rejected = master_.WaitFor(
      "state",
      [](const std::string& j) {
        return HasError(ParseState(j), "orderUpdateError", "orderUpdateId", "0");
      },
      10.0, before);
  ASSERT_GE(rejected, 0);
  EXPECT_EQ(StateAt(rejected).order_update_id(), 1u);
  EXPECT_EQ(StatusOf(StateAt(rejected), "pick-u"), "FINISHED");
  // An update that does not stitch on the last base node is rejected too.
  ASSERT_TRUE(master_.Send("order", OrderJson(4, "order-u", 2, {{"n7", 8, true, {0, 0, 0}, ""}})));
  EXPECT_GE(master_.WaitFor(
                "state",
                [](const std::string& j) {
                  return HasError(ParseState(j), "orderUpdateError", "orderUpdateId", "2");
                },
                10.0, before),
            0);
  ExpectMessagesFollowTheSpecification();
}

TEST_F(Vda5050EndToEndTest, PalletdockdDownFailsThePickWithAnError) {
  StartAgent({3.3, 0.0, 0.0});
  ASSERT_EQ(server_.Stop(SIGTERM, 10.0), 0);
  ASSERT_TRUE(master_.Send(
      "order", OrderJson(1, "order-d", 0, {{"n1", 0, true, {0, 0, 0}, PickAction("pick-d")}})));
  const int done = WaitForAction("pick-d", {"FINISHED", "FAILED"}, 40.0);
  ASSERT_GE(done, 0);
  const vda5050::State state = StateAt(done);
  EXPECT_EQ(StatusOf(state, "pick-d"), "FAILED");
  EXPECT_EQ(ActionOf(state, "pick-d")->result_description().rfind("palletdockd: ", 0), 0u)
      << ActionOf(state, "pick-d")->result_description();
  EXPECT_TRUE(HasError(state, "palletdockError", "actionId", "pick-d"));
  EXPECT_LT(std::hypot(vehicle_->Truth().x, vehicle_->Truth().y), 1e-3);
  ExpectMessagesFollowTheSpecification();
}

TEST_F(Vda5050EndToEndTest, InstantFinePositioningDocksToTheForkEntry) {
  StartAgent({3.4, -0.1, 0.06});
  ASSERT_TRUE(master_.Send("instantActions", InstantJson(1, "finePositioning", "fine-1")));
  const int done = WaitForAction("fine-1", {"FINISHED", "FAILED"}, 40.0);
  ASSERT_GE(done, 0);
  const vda5050::State state = StateAt(done);
  ASSERT_NE(ActionOf(state, "fine-1"), nullptr);
  EXPECT_EQ(ActionOf(state, "fine-1")->action_status(), "FINISHED")
      << ActionOf(state, "fine-1")->result_description();
  ExpectDockedWithinBars();
  EXPECT_TRUE(state.loads().empty());  // positioned, not picked
  EXPECT_EQ(vehicle_->ForkHeight(), 0.0);
  ExpectMessagesFollowTheSpecification();
}

// A broker that admits only known users: the agent's credentials get it in,
// wrong ones do not.
TEST(Vda5050BrokerCredentials, TheAgentConnectsWithItsCredentialsOnly) {
  MosquittoProcess broker;
  std::string error;
  ASSERT_TRUE(broker.StartWithPassword("truck", "s3cret", &error)) << error;
  MasterControl master;
  ASSERT_TRUE(master.Connect(broker.uri(), kPrefix, &error, "truck", "s3cret")) << error;
  client::PalletdockClient palletdock("127.0.0.1:1");  // never called here
  StatusOr<std::unique_ptr<vda5050::SimulatedVehicle>> vehicle =
      vda5050::SimulatedVehicle::Create({});
  ASSERT_TRUE(vehicle.ok());
  auto online = [](const std::string& j) { return j.find("\"ONLINE\"") != std::string::npos; };
  vda5050::AgentOptions options;
  options.broker_uri = broker.uri();
  options.serial_number = kSerial;
  options.username = "truck";
  {
    options.password = "wrong";
    vda5050::Agent agent(options, &palletdock, vehicle->get());
    ASSERT_TRUE(agent.Start(&error)) << error;
    EXPECT_LT(master.WaitFor("connection", online, 3.0), 0) << "in with a wrong password";
    EXPECT_FALSE(agent.connected());
  }
  options.password = "s3cret";
  vda5050::Agent agent(options, &palletdock, vehicle->get());
  ASSERT_TRUE(agent.Start(&error)) << error;
  EXPECT_GE(master.WaitFor("connection", online, 10.0), 0);
  EXPECT_GE(master.WaitFor(
                "factsheet", [](const std::string&) { return true; }, 5.0),
            0);
}

// A broker that takes TLS with client certificates only: the agent with the
// fleet's CA and its certificate comes online; without its certificate it
// stays out.
TEST(Vda5050BrokerTls, TheAgentConnectsOverMutualTls) {
  char pattern[] = "/tmp/palletdock-vda5050-pki-XXXXXX";
  ASSERT_NE(mkdtemp(pattern), nullptr);
  const std::string dir = pattern;
  const std::string key = "-newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes";
  std::string out;
  const std::string make =
      "cd '" + dir + "' && openssl req -x509 " + key +
      " -days 2 -subj /CN=fleet-ca -keyout ca.key -out ca.pem && "
      "printf 'subjectAltName=DNS:localhost,IP:127.0.0.1\\n' > server.ext && "
      "openssl req " +
      key +
      " -subj /CN=localhost -keyout server.key -out server.csr && "
      "openssl x509 -req -days 2 -in server.csr -CA ca.pem -CAkey ca.key -CAcreateserial "
      "-out server.pem -extfile server.ext && "
      "openssl req " +
      key +
      " -subj /CN=truck-sim-1 -keyout truck.key -out truck.csr && "
      "openssl x509 -req -days 2 -in truck.csr -CA ca.pem -CAkey ca.key -CAcreateserial "
      "-out truck.pem && chmod a+r *.key";
  ASSERT_EQ(testing::RunCommand(make + " 2>&1", &out), 0) << out;
  MosquittoProcess broker;
  std::string error;
  ASSERT_TRUE(
      broker.StartWithTls(dir + "/ca.pem", dir + "/server.pem", dir + "/server.key", &error))
      << error;
  MasterControl master;  // on the plaintext listener
  ASSERT_TRUE(master.Connect(broker.uri(), kPrefix, &error)) << error;
  client::PalletdockClient palletdock("127.0.0.1:1");  // never called here
  StatusOr<std::unique_ptr<vda5050::SimulatedVehicle>> vehicle =
      vda5050::SimulatedVehicle::Create({});
  ASSERT_TRUE(vehicle.ok());
  auto online = [](const std::string& j) { return j.find("\"ONLINE\"") != std::string::npos; };
  vda5050::AgentOptions options;
  options.broker_uri = "ssl://127.0.0.1:" + std::to_string(broker.tls_port());
  options.serial_number = kSerial;
  options.tls_ca_file = dir + "/ca.pem";
  {
    vda5050::Agent agent(options, &palletdock, vehicle->get());  // no client certificate
    ASSERT_TRUE(agent.Start(&error)) << error;
    EXPECT_LT(master.WaitFor("connection", online, 3.0), 0) << "in without a certificate";
  }
  options.tls_cert_file = dir + "/truck.pem";
  options.tls_key_file = dir + "/truck.key";
  vda5050::Agent agent(options, &palletdock, vehicle->get());
  ASSERT_TRUE(agent.Start(&error)) << error;
  EXPECT_GE(master.WaitFor("connection", online, 10.0), 0);
  EXPECT_TRUE(agent.connected());
  agent.Stop();
  testing::RunCommand("rm -rf '" + dir + "'", &out);
}

// The program as a user runs it: ONLINE, OFFLINE at SIGTERM, and the last
// will CONNECTIONBROKEN from the broker when it dies without a word.
TEST(Vda5050Program, PublishesOnlineOfflineAndItsLastWill) {
  MosquittoProcess broker;
  std::string error;
  ASSERT_TRUE(broker.Start(&error)) << error;
  MasterControl master;
  ASSERT_TRUE(master.Connect(broker.uri(), kPrefix, &error)) << error;
  auto run = [&]() {
    const pid_t pid = fork();
    if (pid == 0) {
      const std::string uri = broker.uri();
      execl(PALLETDOCK_VDA5050_PATH, PALLETDOCK_VDA5050_PATH, "--simulate", "--broker", uri.c_str(),
            "--server", "127.0.0.1:1", "--serial", kSerial, static_cast<char*>(nullptr));
      _exit(127);
    }
    return pid;
  };
  auto with_state = [](const std::string& state) {
    return
        [state](const std::string& j) { return j.find("\"" + state + "\"") != std::string::npos; };
  };
  pid_t pid = run();
  ASSERT_GT(pid, 0);
  int online = master.WaitFor("connection", with_state("ONLINE"), 10.0);
  ASSERT_GE(online, 0);
  kill(pid, SIGTERM);
  int status = 0;
  waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  EXPECT_GE(master.WaitFor("connection", with_state("OFFLINE"), 5.0, online), 0);
  pid = run();
  ASSERT_GT(pid, 0);
  online = master.WaitFor("connection", with_state("ONLINE"), 10.0, online + 1);
  ASSERT_GE(online, 0);
  kill(pid, SIGKILL);
  waitpid(pid, &status, 0);
  const int broken = master.WaitFor("connection", with_state("CONNECTIONBROKEN"), 10.0, online);
  ASSERT_GE(broken, 0);
  for (const std::string& p : testing::ConnectionProblems(master.Messages()[broken].payload))
    ADD_FAILURE() << p;
  EXPECT_TRUE(master.Messages()[broken].retained ||
              master.Messages()[broken].payload.find("\"headerId\":1") != std::string::npos)
      << master.Messages()[broken].payload;  // the will: 2 x session 0 + 1
}

TEST_F(Vda5050EndToEndTest, BadInputIsReportedAsTheSpecificationSaysAndNothingCrashes) {
  StartAgent({3.2, 0.1, 0.05});
  auto wait_error = [&](const std::string& type, const std::string& key, const std::string& value) {
    return master_.WaitFor(
        "state", [&](const std::string& j) { return HasError(ParseState(j), type, key, value); },
        10.0);
  };
  // Not JSON at all.
  ASSERT_TRUE(master_.Send("order", "{\"headerId\": 1, \"orderId\": "));
  EXPECT_GE(wait_error("validationError", "topic", "order"), 0);
  ASSERT_TRUE(master_.Send("instantActions", "[1, 2, 3"));
  EXPECT_GE(wait_error("validationError", "topic", "instantActions"), 0);
  // A field of the wrong type, a required field missing.
  ASSERT_TRUE(master_.Send("order", "{" + Header(2) + ", \"orderId\": 5, \"orderUpdateId\": 0}"));
  ASSERT_TRUE(master_.Send(
      "order", "{" + Header(3) + ", \"orderUpdateId\": 0, \"nodes\": [], \"edges\": []}"));
  EXPECT_GE(wait_error("validationError", "field", "orderId"), 0);
  // Another vehicle's order.
  ASSERT_TRUE(
      master_.Send("order", OrderJson(4, "order-x", 0, {{"n1", 0, true, {0, 0, 0}, ""}}, "sim-2")));
  EXPECT_GE(wait_error("validationError", "serialNumber", "sim-2"), 0);
  // An action type this vehicle does not know: orderError naming the action.
  ASSERT_TRUE(master_.Send("order",
                           OrderJson(5, "order-y", 0,
                                     {{"n1",
                                       0,
                                       true,
                                       {0, 0, 0},
                                       "{\"actionType\": \"dance\", \"actionId\": \"dance-1\", "
                                       "\"blockingType\": \"NONE\", \"actionParameters\": []}"}})));
  EXPECT_GE(wait_error("orderError", "actionId", "dance-1"), 0);
  // Edges that do not chain the nodes.
  std::string broken =
      OrderJson(6, "order-z", 0, {{"n1", 0, true, {0, 0, 0}, ""}, {"n2", 2, true, {1, 0, 0}, ""}});
  broken.replace(broken.find("\"startNodeId\": \"n1\""), 19, "\"startNodeId\": \"n9\"");
  ASSERT_TRUE(master_.Send("order", broken));
  EXPECT_GE(wait_error("validationError", "orderId", "order-z"), 0);
  // An unknown instant action fails on its own; cancelOrder without an order too.
  ASSERT_TRUE(master_.Send("instantActions", InstantJson(7, "selfDestruct", "sd-1")));
  const int unknown = WaitForAction("sd-1", {"FAILED"}, 10.0);
  ASSERT_GE(unknown, 0);
  EXPECT_TRUE(HasError(StateAt(unknown), "orderActionError", "actionId", "sd-1"));
  ASSERT_TRUE(master_.Send("instantActions", InstantJson(8, "cancelOrder", "cancel-0")));
  EXPECT_GE(wait_error("noOrderToCancel", "actionId", "cancel-0"), 0);
  // None of it was taken as an order: the truck never moved.
  vda5050::State s = agent_->CurrentState();
  EXPECT_EQ(s.order_id(), "");
  EXPECT_LT(std::hypot(vehicle_->Truth().x, vehicle_->Truth().y), 1e-3);
  // And the agent still works: detectObject finds the pallet where it is.
  ASSERT_TRUE(master_.Send("instantActions", InstantJson(9, "detectObject", "detect-1")));
  const int detected = WaitForAction("detect-1", {"FINISHED", "FAILED"}, 30.0);
  ASSERT_GE(detected, 0);
  const vda5050::State with_detection = StateAt(detected);
  const vda5050::ActionState* d = ActionOf(with_detection, "detect-1");
  ASSERT_NE(d, nullptr);
  ASSERT_EQ(d->action_status(), "FINISHED") << d->result_description();
  double x = 0, y = 0, theta = 0;
  ASSERT_EQ(std::sscanf(d->result_description().c_str(),
                        "pallet at x %lf m, y %lf m, theta %lf rad", &x, &y, &theta),
            3)
      << d->result_description();
  EXPECT_NEAR(x, pallet_.x, 0.03);
  EXPECT_NEAR(y, pallet_.y, 0.03);
  EXPECT_NEAR(theta, pallet_.theta, DegToRad(1.5));
  ExpectMessagesFollowTheSpecification();
}

}  // namespace
}  // namespace palletdock
