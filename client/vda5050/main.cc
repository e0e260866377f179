// palletdock-vda5050: the onboard VDA 5050 agent (docs/vda5050.md). With
// --simulate it drives the simulated forklift, so that a master control can
// be tried against it without a truck.
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "client/lib/palletdock_client.h"
#include "client/vda5050/agent.h"
#include "client/vda5050/simulated_vehicle.h"
#include "core/model/builtin_models.h"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }

constexpr const char* kUsage = R"(usage: palletdock-vda5050 --simulate [options]

The VDA 5050 2.x agent of a truck that picks pallets with palletdock: it
connects to the fleet's MQTT broker, publishes connection (last will
CONNECTIONBROKEN), factsheet and state on uagv/v2/MANUFACTURER/SERIAL/...,
and carries out orders whose nodes carry pick, detectObject or
finePositioning through palletdockd. Ctrl-C or SIGTERM publishes OFFLINE and
stops.

  --broker URI            MQTT broker, tcp://HOST:PORT or ssl://HOST:PORT
                          (default tcp://127.0.0.1:1883)
  --mqtt-user NAME, --mqtt-password SECRET
  --mqtt-ca FILE, --mqtt-cert FILE, --mqtt-key FILE   TLS to the broker
  --server HOST:PORT      palletdockd (default 127.0.0.1:50051)
  --tls-ca FILE, --tls-cert FILE, --tls-key FILE, --tls-server-name NAME
                          TLS to palletdockd
  --interface NAME        topic interface name (default uagv)
  --manufacturer NAME     (default palletdock)
  --serial NUMBER         the vehicle's serial number (default sim-1)
  --state-interval S      state at least every S seconds (default 5)
  --simulate              drive the simulated forklift (the only vehicle
                          built in; a real truck implements the Vehicle
                          interface of client/vda5050/vehicle.h)
  --pallet x,y,theta      simulated: a EUR pallet on the map (repeatable;
                          default 4,0.3,0.1)
  --start x,y,theta       simulated: the truck's start on the map (default 0,0,0)
  --time-scale K          simulated: truck seconds per wall second (default 1)
)";

bool ParsePose(const std::string& text, palletdock::Pose2d* pose) {
  return std::sscanf(text.c_str(), "%lf,%lf,%lf", &pose->x, &pose->y, &pose->theta) == 3 &&
         pose->IsFinite();
}

}  // namespace

int main(int argc, char** argv) {
  using namespace palletdock;
  vda5050::AgentOptions options;
  vda5050::SimulatedVehicleOptions sim;
  std::string server = "127.0.0.1:50051";
  std::string ca, cert, key, server_name;
  bool simulate = false;
  std::vector<Pose2d> pallets;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    auto value = [&](std::string* out) {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "palletdock-vda5050: %s needs a value\n", flag.c_str());
        std::exit(2);
      }
      *out = argv[++i];
    };
    auto number = [&](double* out) {
      std::string text;
      value(&text);
      char* end = nullptr;
      *out = std::strtod(text.c_str(), &end);
      if (end == text.c_str() || *end != '\0' || !std::isfinite(*out) || *out < 0.0) {
        std::fprintf(stderr, "palletdock-vda5050: %s: not a number >= 0: %s\n", flag.c_str(),
                     text.c_str());
        std::exit(2);
      }
    };
    std::string text;
    if (flag == "--help" || flag == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (flag == "--broker") {
      value(&options.broker_uri);
    } else if (flag == "--mqtt-user") {
      value(&options.username);
    } else if (flag == "--mqtt-password") {
      value(&options.password);
    } else if (flag == "--mqtt-ca") {
      value(&options.tls_ca_file);
    } else if (flag == "--mqtt-cert") {
      value(&options.tls_cert_file);
    } else if (flag == "--mqtt-key") {
      value(&options.tls_key_file);
    } else if (flag == "--server") {
      value(&server);
    } else if (flag == "--tls-ca") {
      value(&ca);
    } else if (flag == "--tls-cert") {
      value(&cert);
    } else if (flag == "--tls-key") {
      value(&key);
    } else if (flag == "--tls-server-name") {
      value(&server_name);
    } else if (flag == "--interface") {
      value(&options.interface_name);
    } else if (flag == "--manufacturer") {
      value(&options.manufacturer);
    } else if (flag == "--serial") {
      value(&options.serial_number);
    } else if (flag == "--state-interval") {
      number(&options.state_interval);
    } else if (flag == "--simulate") {
      simulate = true;
    } else if (flag == "--pallet" || flag == "--start") {
      value(&text);
      Pose2d pose;
      if (!ParsePose(text, &pose)) {
        std::fprintf(stderr, "palletdock-vda5050: %s: expected x,y,theta: %s\n", flag.c_str(),
                     text.c_str());
        return 2;
      }
      if (flag == "--pallet")
        pallets.push_back(pose);
      else
        sim.start = pose;
    } else if (flag == "--time-scale") {
      number(&sim.time_scale);
    } else {
      std::fprintf(stderr, "palletdock-vda5050: unknown option %s (see --help)\n", flag.c_str());
      return 2;
    }
  }
  if (!simulate) {
    std::fprintf(stderr,
                 "palletdock-vda5050: only the simulated vehicle is built in: pass --simulate "
                 "(a real truck links the agent library with its own Vehicle)\n");
    return 2;
  }
  if (options.serial_number.empty() || options.manufacturer.empty() ||
      options.interface_name.empty()) {
    std::fprintf(stderr, "palletdock-vda5050: --serial, --manufacturer, --interface: empty\n");
    return 2;
  }
  client::TlsOptions tls;
  if (const grpc::Status s = client::ReadTlsFiles(ca, cert, key, &tls); !s.ok()) {
    std::fprintf(stderr, "palletdock-vda5050: %s\n", s.error_message().c_str());
    return 2;
  }
  tls.server_name = server_name;
  if (pallets.empty()) pallets.push_back({4.0, 0.3, 0.1});
  for (const Pose2d& p : pallets) sim.scene.pallets.push_back({*BuiltinModel("euro"), p});
  StatusOr<std::unique_ptr<vda5050::SimulatedVehicle>> vehicle =
      vda5050::SimulatedVehicle::Create(sim);
  if (!vehicle.ok()) {
    std::fprintf(stderr, "palletdock-vda5050: simulated vehicle: %s\n",
                 vehicle.status().message().c_str());
    return 2;
  }
  options.log = [](const std::string& line) {
    std::fprintf(stderr, "palletdock-vda5050: %s\n", line.c_str());
  };
  client::PalletdockClient palletdock(server, tls);
  vda5050::Agent agent(options, &palletdock, vehicle->get());
  std::string error;
  if (!agent.Start(&error)) {
    std::fprintf(stderr, "palletdock-vda5050: %s\n", error.c_str());
    return 2;
  }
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
