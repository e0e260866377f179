// palletdock-vda5050: the onboard VDA 5050 agent (docs/vda5050.md). With
// --simulate it drives the simulated forklift, so that a master control can
// be tried against it without a truck.
#include <chrono>
#include <csignal>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "client/lib/palletdock_client.h"
#include "client/vda5050/agent.h"
#include "client/vda5050/simulated_vehicle.h"
#include "core/cli/command_line.h"
#include "core/cli/flag.h"
#include "core/model/builtin_models.h"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }

using palletdock::cli::Flag;

const std::vector<Flag>& Flags() {
  static const std::vector<Flag> flags = {
      {"broker", "URI", "the fleet's MQTT broker, tcp://HOST:PORT or ssl://HOST:PORT",
       "tcp://127.0.0.1:1883"},
      {"mqtt-user", "NAME", "user name at the broker"},
      {"mqtt-password", "SECRET", "password at the broker"},
      {"mqtt-ca", "FILE", "PEM roots the broker's certificate must chain to (ssl://)"},
      {"mqtt-cert", "FILE", "PEM client certificate for the broker (mutual TLS)"},
      {"mqtt-key", "FILE", "PEM key of --mqtt-cert"},
      {"server", "HOST:PORT", "palletdockd", "127.0.0.1:50051"},
      {"tls-ca", "FILE", "PEM roots palletdockd's certificate must chain to"},
      {"tls-cert", "FILE", "PEM client certificate for palletdockd (mutual TLS)"},
      {"tls-key", "FILE", "PEM key of --tls-cert"},
      {"tls-server-name", "NAME", "name to check palletdockd's certificate against"},
      {"interface", "NAME", "the topics' interface name", "uagv"},
      {"manufacturer", "NAME", "the vehicle's manufacturer (topics and headers)", "palletdock"},
      {"serial", "NUMBER", "the vehicle's serial number (topics, headers, Dock truck id)", "sim-1"},
      {"state-interval", "S", "a state at least every S seconds (and on every change)", "5"},
      {"simulate", "",
       "drive the simulated forklift (the only vehicle built in; a real truck links the agent "
       "library with its own Vehicle, client/vda5050/vehicle.h)"},
      {"pallet", "x,y,theta", "simulated: a EUR pallet on the map (repeatable)", "4,0.3,0.1"},
      {"start", "x,y,theta", "simulated: the truck's start on the map", "0,0,0"},
      {"time-scale", "K", "simulated: truck seconds per wall second (0: unpaced)", "1"},
      {"help", "", "this text"},
  };
  return flags;
}

int Fail(const std::string& message) {
  std::fprintf(stderr, "palletdock-vda5050: %s\n", message.c_str());
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace palletdock;
  const StatusOr<cli::CommandLine> parsed =
      cli::CommandLine::Parse(std::vector<std::string>(argv + 1, argv + argc), Flags());
  if (!parsed.ok()) return Fail(parsed.status().message());
  const cli::CommandLine& line = *parsed;
  if (line.Has("help")) {
    std::printf(
        "usage: palletdock-vda5050 --simulate [options]\n\n"
        "The VDA 5050 2.x agent of a truck that picks pallets with palletdock: it connects to the\n"
        "fleet's MQTT broker, publishes connection (last will CONNECTIONBROKEN), factsheet and\n"
        "state on INTERFACE/v2/MANUFACTURER/SERIAL/..., and carries out orders whose nodes carry\n"
        "pick, detectObject or finePositioning through palletdockd (docs/vda5050.md). Ctrl-C or\n"
        "SIGTERM publishes OFFLINE and stops.\n\n%s",
        cli::FlagHelp(Flags()).c_str());
    return 0;
  }
  if (!line.positional().empty()) return Fail("unexpected argument " + line.positional()[0]);
  if (!line.Has("simulate"))
    return Fail(
        "only the simulated vehicle is built in: pass --simulate (a real truck links the agent "
        "library with its own Vehicle)");

  vda5050::AgentOptions options;
  options.broker_uri = line.Value("broker").value_or(options.broker_uri);
  options.username = line.Value("mqtt-user").value_or("");
  options.password = line.Value("mqtt-password").value_or("");
  options.tls_ca_file = line.Value("mqtt-ca").value_or("");
  options.tls_cert_file = line.Value("mqtt-cert").value_or("");
  options.tls_key_file = line.Value("mqtt-key").value_or("");
  options.interface_name = line.Value("interface").value_or(options.interface_name);
  options.manufacturer = line.Value("manufacturer").value_or(options.manufacturer);
  options.serial_number = line.Value("serial").value_or(options.serial_number);
  if (options.serial_number.empty() || options.manufacturer.empty() ||
      options.interface_name.empty())
    return Fail("--serial, --manufacturer, --interface: must not be empty");
  const StatusOr<double> interval = line.Double("state-interval", options.state_interval);
  if (!interval.ok()) return Fail(interval.status().message());
  if (!(*interval > 0.0 && *interval <= 30.0))
    return Fail("--state-interval: must be in (0, 30] s (the specification's 30 s at most)");
  options.state_interval = *interval;

  vda5050::SimulatedVehicleOptions sim;
  const StatusOr<double> scale = line.Double("time-scale", sim.time_scale);
  if (!scale.ok()) return Fail(scale.status().message());
  sim.time_scale = *scale;
  if (line.Has("start")) {
    const StatusOr<std::vector<double>> start = line.Doubles("start", 3, {2});
    if (!start.ok()) return Fail(start.status().message());
    sim.start = {(*start)[0], (*start)[1], (*start)[2]};
  }
  std::vector<std::string> pallets = line.Values("pallet");
  if (pallets.empty()) pallets.push_back("4,0.3,0.1");
  for (std::size_t i = 0; i < pallets.size(); ++i) {
    const StatusOr<cli::CommandLine> one =
        cli::CommandLine::Parse({"--pallet", pallets[i]}, Flags());
    const StatusOr<std::vector<double>> p =
        one.ok() ? one->Doubles("pallet", 3, {2}) : StatusOr<std::vector<double>>(one.status());
    if (!p.ok()) return Fail(p.status().message());
    sim.scene.pallets.push_back({*BuiltinModel("euro"), {(*p)[0], (*p)[1], (*p)[2]}});
  }

  client::TlsOptions tls;
  if (const grpc::Status s = client::ReadTlsFiles(line.Value("tls-ca").value_or(""),
                                                  line.Value("tls-cert").value_or(""),
                                                  line.Value("tls-key").value_or(""), &tls);
      !s.ok())
    return Fail(s.error_message());
  tls.server_name = line.Value("tls-server-name").value_or("");
  const std::string server = line.Value("server").value_or("127.0.0.1:50051");

  StatusOr<std::unique_ptr<vda5050::SimulatedVehicle>> vehicle =
      vda5050::SimulatedVehicle::Create(sim);
  if (!vehicle.ok()) return Fail("simulated vehicle: " + vehicle.status().message());
  options.log = [](const std::string& text) {
    std::fprintf(stderr, "palletdock-vda5050: %s\n", text.c_str());
  };
  client::PalletdockClient palletdock(server, tls);
  vda5050::Agent agent(options, &palletdock, vehicle->get());
  std::string error;
  if (!agent.Start(&error)) return Fail(error);
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  std::printf("palletdock-vda5050: %s on %s, topics %s*, palletdockd %s\n",
              options.serial_number.c_str(), options.broker_uri.c_str(), agent.Topic("").c_str(),
              server.c_str());
  std::fflush(stdout);
  while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  agent.Stop();
  return 0;
}
