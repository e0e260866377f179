#ifndef PALLETDOCK_CLIENT_VDA5050_AGENT_H_
#define PALLETDOCK_CLIENT_VDA5050_AGENT_H_

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "client/lib/palletdock_client.h"
#include "client/vda5050/pallet_docking.h"
#include "client/vda5050/vda5050_validation.h"
#include "client/vda5050/vehicle.h"
#include "vda5050_messages.pb.h"

namespace mqtt {
class async_client;
}

namespace palletdock::vda5050 {

// What the factsheet says of the truck: the integrator's figures (the
// defaults are the simulated tricycle forklift's).
struct TruckDescription {
  std::string series_name = "palletdock simulated forklift";
  std::string agv_kinematic = "THREEWHEEL";               // DIFF, OMNI or THREEWHEEL
  double max_load_mass = 1000.0;                          // kg
  double speed_min = 0.03, speed_max = 1.2;               // m/s
  double acceleration_max = 0.6, deceleration_max = 0.6;  // m/s^2
  double height_max = 2.0;                                // m, forks
  double width = 1.0, length = 2.0;                       // m
};

struct AgentOptions {
  // The fleet's broker: tcp://HOST:PORT, or ssl://HOST:PORT with the TLS files.
  std::string broker_uri = "tcp://127.0.0.1:1883";
  std::string username, password;
  std::string tls_ca_file, tls_cert_file, tls_key_file;
  // Topics are interface/majorVersion/manufacturer/serialNumber/<topic>.
  std::string interface_name = "uagv";
  std::string major_version = "v2";
  std::string version = "2.0.0";  // the headers' version
  std::string manufacturer = "palletdock";
  std::string serial_number = "sim-1";
  // A state goes out on every change and at least this often (the
  // specification asks for at least every 30 s).
  double state_interval = 5.0;  // s
  double keep_alive = 5.0;      // s: how soon the broker sees a dead agent
  // The pallet model picked when a pick's loadType names none of ours.
  std::string default_model = "euro";
  // Fork height after a pick, metres above a pick's `height`.
  double lift_height = 0.1;
  // Stated in the factsheet: seconds a pick takes after docking.
  double pick_time = 2.0;
  TruckDescription truck;
  PalletDockingOptions docking;
  // Where the agent says what it does in words (connections, orders taken
  // or rejected, actions' ends); unset: nowhere.
  std::function<void(const std::string&)> log;
};

// The onboard VDA 5050 agent: connection (with a last will), factsheet and
// state over MQTT; orders and instant actions carried out with the vehicle
// and palletdockd (docs/vda5050.md). One worker thread drives and docks;
// MQTT callbacks only accept, reject and flag.
class Agent {
 public:
  Agent(AgentOptions options, client::PalletdockClient* palletdock, Vehicle* vehicle);
  ~Agent();

  // Connects (and keeps reconnecting) to the broker and starts the worker.
  // An error when the options are unusable (a bad URI or TLS file); an
  // unreachable broker is retried, not an error.
  bool Start(std::string* error);
  // Publishes OFFLINE, disconnects, stops the worker (a running docking is
  // cancelled first).
  void Stop();

  bool connected() const;
  // The state as it would be published now (for tests and logs).
  State CurrentState();
  std::string Topic(const std::string& leaf) const;

 private:
  struct Job;  // an order's node step or an instant action to run on the worker
  void OnConnected();
  void OnMessage(const std::string& topic, const std::string& payload);
  void HandleOrder(const std::string& payload);
  void HandleInstantActions(const std::string& payload);
  void AcceptOrderLocked(const Order& order, bool update);
  void InstantLocked(const Action& action);
  void PublishState();
  void Publish(const std::string& leaf, const std::string& json, int qos, bool retained);
  // The connection message; each broker session's ONLINE has headerId 2s,
  // its last will and its OFFLINE 2s + 1, so that the headerId of the
  // connection topic increases although the will is written before ONLINE.
  std::string ConnectionJson(const std::string& state, std::uint32_t header_id);
  std::string FactsheetJson();
  State BuildStateLocked();
  ActionState* FindActionLocked(const std::string& action_id);
  void SetActionLocked(const std::string& action_id, const std::string& status,
                       const std::string& description = "");
  void WorkerLoop();
  void PublisherLoop();
  void RunNode(std::size_t index);
  void RunAction(const Action& action, bool instant);
  Vehicle::Drive Control(bool order_step);
  void FinishCancelLocked();
  void Log(const std::string& line) const {
    if (options_.log) options_.log(line);
  }

  const AgentOptions options_;
  client::PalletdockClient* palletdock_;
  Vehicle* vehicle_;
  Identity identity_;
  Capabilities capabilities_;
  std::unique_ptr<mqtt::async_client> mqtt_;
  std::atomic<bool> stopping_{false};
  std::string last_connect_error_;  // the publisher thread's: logged once per change

  std::mutex mutex_;  // guards everything below
  std::condition_variable wake_;
  std::map<std::string, std::uint32_t> header_ids_;   // per topic
  std::atomic<std::uint32_t> connection_session_{0};  // of the next connect
  std::atomic<std::uint32_t> online_session_{0};      // of the last ONLINE
  // The current order: every node and edge still to traverse (base and
  // horizon); nodes_[next_node_] is the next one to reach.
  std::string order_id_;
  std::uint32_t order_update_id_ = 0;
  std::string zone_set_id_;
  std::vector<Node> nodes_;
  std::vector<Edge> edges_;
  std::size_t next_node_ = 0;
  std::string last_node_id_;
  std::uint32_t last_node_sequence_id_ = 0;
  std::vector<ActionState> action_states_;
  std::vector<Error> errors_;
  std::vector<Load> loads_;
  std::deque<Action> instant_jobs_;
  bool paused_ = false;
  bool cancel_requested_ = false;
  std::string cancel_action_id_;
  std::vector<std::string> pause_actions_;  // startPause/stopPause to finish once standing
  bool driving_ = false;
  bool busy_ = false;  // the worker runs a step
  std::string running_action_id_;
  std::thread worker_;
  std::thread publisher_;
};

}  // namespace palletdock::vda5050

#endif  // PALLETDOCK_CLIENT_VDA5050_AGENT_H_
