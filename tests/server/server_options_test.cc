// palletdockd's command line and config file, generated from one table
// (server_options.cc): every ServerConfig field is read, each lands in the
// option it names, flags override the file, and the docs list every key.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "google/protobuf/descriptor.h"
#include "palletdock/v1/server_config.pb.h"
#include "server/server_options.h"
#include "tests/support/temp_dir.h"

namespace palletdock::server {
namespace {

// Every scalar field of `descriptor` as a dotted path ("limits.max_streams").
void LeafPaths(const google::protobuf::Descriptor* descriptor, const std::string& prefix,
               std::set<std::string>* out) {
  for (int i = 0; i < descriptor->field_count(); ++i) {
    const google::protobuf::FieldDescriptor* field = descriptor->field(i);
    if (field->message_type() != nullptr)
      LeafPaths(field->message_type(), prefix + field->name() + ".", out);
    else
      out->insert(prefix + field->name());
  }
}

std::string WriteFile(const std::string& name, const std::string& text) {
  const std::string path = (ProcessTempDir() / name).string();
  std::ofstream(path) << text;
  return path;
}

TEST(ServerOptionsTableTest, ReadsEveryServerConfigFieldAndNoOther) {
  std::set<std::string> fields;
  LeafPaths(v1::ServerConfig::descriptor(), "", &fields);
  const std::vector<std::string> keys = ServerConfigKeys();
  EXPECT_EQ(std::set<std::string>(keys.begin(), keys.end()), fields);
  EXPECT_EQ(keys.size(), fields.size()) << "a key is listed twice";
  // --help lists each of them.
  const std::string usage = ServerUsage();
  for (const std::string& key : keys) EXPECT_NE(usage.find("  " + key + " "), std::string::npos);
}

TEST(ServerOptionsTableTest, ConfigKeysLandInTheirOptions) {
  const std::string config = WriteFile(
      "keys.json",
      R"({"workers": 3, "limits": {"max_streams": 60, "distance_field_cache_bytes": 1048576},
          "localizer": {"seed": 7, "range_sigma": 0.02}, "planner": {"max_curvature": 2.5},
          "docking": {"final_approach_length": 0.7, "stopping_lag": 0.2, "lookahead": 0.5},
          "tls": {"cert_file": "a.pem", "key_file": "a.key"}, "allow_insecure_plaintext": true,
          "rate_limits": {"stream_messages_burst": 3000},
          "expensive_lane": {"work_units": 5000, "queue_capacity": 3}})");
  const StatusOr<ServerCommandLine> parsed = ParseServerCommandLine({"--config", config});
  ASSERT_TRUE(parsed.ok()) << parsed.status().message();
  const ServerOptions& o = parsed->options;
  EXPECT_EQ(o.workers, 3);
  EXPECT_EQ(o.limits.max_streams, 60);
  EXPECT_EQ(o.limits.distance_field_cache_bytes, 1048576);
  EXPECT_EQ(o.localizer.seed, 7u);
  EXPECT_DOUBLE_EQ(o.localizer.range_sigma, 0.02);
  EXPECT_DOUBLE_EQ(o.planner.limits.max_curvature, 2.5);
  // The Dock stream's plans use the planner's limits.
  EXPECT_DOUBLE_EQ(o.docking.planner.limits.max_curvature, 2.5);
  // One key, two options: the goal's approach and the controller's.
  EXPECT_DOUBLE_EQ(o.docking.goal.final_approach_length, 0.7);
  EXPECT_DOUBLE_EQ(o.docking.controller.final_approach_distance, 0.7);
  EXPECT_DOUBLE_EQ(o.docking.controller.stopping_lead_time, 0.2);
  EXPECT_DOUBLE_EQ(o.docking.controller.lookahead, 0.5);
  EXPECT_EQ(o.tls.cert_file, "a.pem");
  EXPECT_EQ(o.tls.key_file, "a.key");
  EXPECT_TRUE(o.allow_insecure_plaintext);
  EXPECT_DOUBLE_EQ(o.rate_limits.stream_messages.burst, 3000.0);
  EXPECT_DOUBLE_EQ(o.expensive_lane.work_units, 5000.0);
  EXPECT_EQ(o.expensive_lane.queue_capacity, 3);
  EXPECT_EQ(o.expensive_lane.threads, ExpensiveLaneOptions().threads);
  // Untouched keys keep their defaults.
  const ServerOptions defaults;
  EXPECT_EQ(o.limits.max_scans_per_request, defaults.limits.max_scans_per_request);
  EXPECT_DOUBLE_EQ(o.docking.fusion.position_gain, defaults.docking.fusion.position_gain);
}

TEST(ServerOptionsTableTest, FlagsOverrideTheConfigFile) {
  const std::string config =
      WriteFile("override.json", R"({"workers": 2, "docking": {"idle_timeout": 30}})");
  const StatusOr<ServerCommandLine> parsed = ParseServerCommandLine(
      {"--workers=5", "--config", config, "--dock-idle-timeout", "4", "--keepalive-time", "7.5",
       "--allow-insecure-plaintext", "--listen", "0.0.0.0:0"});
  ASSERT_TRUE(parsed.ok()) << parsed.status().message();
  EXPECT_EQ(parsed->options.workers, 5);
  EXPECT_DOUBLE_EQ(parsed->options.dock_streams.idle_timeout, 4.0);
  EXPECT_DOUBLE_EQ(parsed->options.connections.keepalive_time, 7.5);
  EXPECT_TRUE(parsed->options.allow_insecure_plaintext);
  EXPECT_EQ(parsed->options.listen, "0.0.0.0:0");
}

TEST(ServerOptionsTableTest, BadFlagsAreNamed) {
  auto message = [](const std::vector<std::string>& args) {
    const StatusOr<ServerCommandLine> parsed = ParseServerCommandLine(args);
    return parsed.ok() ? std::string("ok") : parsed.status().message();
  };
  EXPECT_NE(message({"--wokers", "2"}).find("--wokers"), std::string::npos);
  EXPECT_NE(message({"--workers", "two"}).find("--workers"), std::string::npos);
  EXPECT_NE(message({"--workers", "99999999999"}).find("--workers"), std::string::npos);
  EXPECT_NE(message({"--drain-seconds", "nan"}).find("--drain-seconds"), std::string::npos);
  EXPECT_NE(message({"--listen"}).find("--listen needs a value"), std::string::npos);
  EXPECT_NE(message({"stray"}).find("unexpected argument 'stray'"), std::string::npos);
  EXPECT_NE(message({"--workers", "300"}).find("workers: must be in [0, 256]"), std::string::npos);
  // --help (or -h) ends the command line: what follows is not looked at.
  for (const char* help : {"--help", "-h"}) {
    const StatusOr<ServerCommandLine> parsed = ParseServerCommandLine({help, "--bogus"});
    ASSERT_TRUE(parsed.ok());
    EXPECT_TRUE(parsed->help);
  }
}

TEST(ServerOptionsTableTest, HelpShowsTheDefaultsOfServerOptions) {
  const std::string usage = ServerUsage();
  EXPECT_NE(usage.find("--listen HOST:PORT"), std::string::npos);
  EXPECT_NE(usage.find("(default 127.0.0.1:50051)"), std::string::npos);
  EXPECT_NE(usage.find("(default 16777216)"), std::string::npos);  // limits.max_message_bytes
  EXPECT_NE(usage.find("(default 0.45)"), std::string::npos);      // docking.lookahead
}

TEST(ServerOptionsTableTest, OperationsDocListsEveryKey) {
  std::ifstream file(std::string(PALLETDOCK_SOURCE_DIR) + "/docs/operations.md");
  ASSERT_TRUE(file) << "docs/operations.md";
  std::stringstream text;
  text << file.rdbuf();
  for (const std::string& key : ServerConfigKeys()) {
    const std::string start = "| `" + key + "` |";
    const size_t row = text.str().find(start);
    ASSERT_NE(row, std::string::npos) << key;
    // | key | flag | default | meaning |: a number the table shows as the
    // default is the one palletdockd uses.
    const std::string line = text.str().substr(row, text.str().find('\n', row) - row);
    std::vector<std::string> cells;
    std::stringstream split(line);
    for (std::string cell; std::getline(split, cell, '|');) cells.push_back(cell);
    ASSERT_GE(cells.size(), 4u) << line;
    // The leading number ("16777216 (16 MiB)", "0 = one per core").
    auto leading_number = [](const std::string& text) {
      const size_t start = text.find_first_not_of(" `");
      if (start == std::string::npos) return std::string();
      const size_t end = text.find_first_not_of("0123456789.", start);
      return text.substr(start, end == std::string::npos ? end : end - start);
    };
    const std::string actual = leading_number(ServerConfigDefault(key));
    if (!actual.empty()) {
      EXPECT_EQ(leading_number(cells[3]), actual) << key << ": " << line;
    }
  }
}

}  // namespace
}  // namespace palletdock::server
