// palletdockd's command line and config file, generated from one table
// (server_settings.cc): every ServerConfig field is read, each lands in the
// option it names, flags override the file, values of the wrong type or out
// of range are errors naming the key, and docs/operations.md shows the table.
#include "server/server_options.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include "google/protobuf/descriptor.h"
#include "palletdock/v1/server_config.pb.h"
#include "proto/convert/json_io.h"
#include "server/server_settings.h"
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
  // One planner for PlanPath and the Dock stream's plans.
  EXPECT_DOUBLE_EQ(o.docking.planner.limits.max_curvature, 2.5);
  // The goal's approach (the session gives its controller the same length).
  EXPECT_DOUBLE_EQ(o.docking.goal.final_approach_length, 0.7);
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
  EXPECT_EQ(message({"--workers", "300"}), "workers (--workers): must be in [0, 256], not 300");
  // --help (or -h) ends the command line: what follows is not looked at.
  for (const char* help : {"--help", "-h"}) {
    const StatusOr<ServerCommandLine> parsed = ParseServerCommandLine({help, "--bogus"});
    ASSERT_TRUE(parsed.ok());
    EXPECT_TRUE(parsed->help);
  }
}

TEST(ServerOptionsTableTest, HelpShowsTheDefaultsOfServerOptions) {
  // --help's lines wrapped back into one.
  std::string usage;
  for (const char c : ServerUsage()) {
    const bool space = std::isspace(static_cast<unsigned char>(c));
    if (!space || (!usage.empty() && usage.back() != ' ')) usage += space ? ' ' : c;
  }
  EXPECT_NE(usage.find("--listen HOST:PORT"), std::string::npos);
  EXPECT_NE(usage.find("(default 127.0.0.1:50051)"), std::string::npos);
  // limits.max_message_bytes, docking.lookahead, --workers: range, unit and
  // default.
  EXPECT_NE(usage.find("(in [1024, 1073741824] bytes; default 16777216)"), std::string::npos);
  EXPECT_NE(usage.find("(> 0 m; default 0.45)"), std::string::npos);
  EXPECT_NE(usage.find("(in [0, 256]; default 0: one per core)"), std::string::npos);
}

// The message of parsing `args`, "ok" when they parse.
std::string ParseMessage(const std::vector<std::string>& args) {
  const StatusOr<ServerCommandLine> parsed = ParseServerCommandLine(args);
  return parsed.ok() ? std::string("ok") : parsed.status().message();
}

// The message of a config file holding `json`, its directory left out
// ("typed.json: workers: ...").
std::string ConfigMessage(const std::string& json) {
  const std::string path = WriteFile("typed.json", json);
  std::string message = ParseMessage({"--config", path});
  if (message.rfind(path, 0) == 0) message.replace(0, path.size(), "typed.json");
  return message;
}

TEST(ServerOptionsTableTest, ConfigValuesOfTheWrongTypeAreErrorsNamingTheKey) {
  // protobuf's JSON parser takes "yes", "no" and "1" for a bool: a quoted
  // "no" must not be read as anything at all.
  EXPECT_NE(ConfigMessage(R"({"allow_insecure_plaintext": "yes", "listen": "0.0.0.0:0"})")
                .find("typed.json: allow_insecure_plaintext: must be true or false"),
            std::string::npos);
  EXPECT_NE(ConfigMessage(R"({"fleet_page": "no"})").find("typed.json: fleet_page: must be true"),
            std::string::npos);
  // The lowerCamelCase spelling protobuf also accepts is checked alike.
  EXPECT_NE(ConfigMessage(R"({"fleetPage": "1"})").find("fleet_page: must be true"),
            std::string::npos);
  // A bare string where the key is a list.
  EXPECT_NE(ConfigMessage(R"({"models": {"files": "site.json"}})")
                .find("typed.json: models.files: must be a list"),
            std::string::npos);
  // What protobuf itself refuses still names the key.
  EXPECT_NE(ConfigMessage(R"({"workers": "two"})").find("typed.json: workers: "),
            std::string::npos);
  EXPECT_NE(ConfigMessage(R"({"tls": {"cert_file": 3}})").find("typed.json: tls.cert_file: "),
            std::string::npos);
  // Real bools, nulls and quoted numbers (protobuf's JSON mapping) still work.
  EXPECT_EQ(ConfigMessage(R"({"fleet_page": false, "workers": "3", "limits": null})"), "ok");
}

TEST(ServerOptionsTableTest, OutOfRangeConfigValuesAreErrorsNamingTheKey) {
  // Each of these started a server before (one overflowed the message size
  // gRPC is given, the others asked for a billion streams or rounds).
  EXPECT_EQ(ConfigMessage(R"({"limits": {"max_message_bytes": 2147483647}})"),
            "typed.json: limits.max_message_bytes: must be in [1024, 1073741824] bytes, not "
            "2147483647");
  EXPECT_EQ(ConfigMessage(R"({"limits": {"max_streams": 1000000000}})"),
            "typed.json: limits.max_streams: must be in [1, 100000], not 1000000000");
  EXPECT_EQ(ConfigMessage(R"({"localizer": {"max_attempts": 2000000000}})"),
            "typed.json: localizer.max_attempts: must be in [1, 1000], not 2000000000");
  EXPECT_EQ(ConfigMessage(R"({"docking": {"fix_gain": 1.5}})"),
            "typed.json: docking.fix_gain: must be in (0, 1], not 1.5");
  EXPECT_EQ(ConfigMessage(R"({"drain_seconds": "Infinity"})"),
            "typed.json: drain_seconds: must be >= 0 s, not Infinity");
  EXPECT_EQ(ConfigMessage(R"({"connections": {"handshake_timeout": 0.05}})"),
            "typed.json: connections.handshake_timeout: must be in [0.1, 2000000] s, not 0.05");
  // The bounds themselves are in range.
  EXPECT_EQ(ConfigMessage(R"({"limits": {"max_message_bytes": 1073741824, "max_streams": 1},
                              "localizer": {"max_attempts": 1000}, "docking": {"fix_gain": 1}})"),
            "ok");
  // Flags are checked against the same ranges.
  EXPECT_EQ(ParseMessage({"--keepalive-time", "0.5"}),
            "connections.keepalive_time (--keepalive-time): must be in [1, 2000000] s, not 0.5");
  EXPECT_EQ(ParseMessage({"--workers", "-1"}), "workers (--workers): must be in [0, 256], not -1");
}

TEST(ServerOptionsTableTest, RelationsBetweenSettingsAreChecked) {
  EXPECT_NE(ConfigMessage(R"({"rate_limits": {"requests_burst": 0.5}})")
                .find("rate_limits.requests_burst: must be >= 1"),
            std::string::npos);
  // A disabled bucket needs no burst.
  EXPECT_EQ(ConfigMessage(R"({"rate_limits": {"requests_per_second": 0, "requests_burst": 0}})"),
            "ok");
  EXPECT_NE(ConfigMessage(R"({"limits": {"max_session_image_bytes": 1000,
                                         "max_image_memory_bytes": 999}})")
                .find("limits.max_image_memory_bytes: must be >= limits.max_session_image_bytes"),
            std::string::npos);
  EXPECT_NE(ConfigMessage(R"({"docking": {"drift_gain": 0.5, "heading_fix_gain": 0.2}})")
                .find("docking.drift_gain"),
            std::string::npos);
}

// The rows between the markers of docs/operations.md's settings table.
std::string DocumentedTable() {
  std::ifstream file(std::string(PALLETDOCK_SOURCE_DIR) + "/docs/operations.md");
  std::stringstream text;
  text << file.rdbuf();
  const std::string doc = text.str();
  const std::string begin = "<!-- palletdockd --print-config-table -->\n";
  const std::string end = "<!-- end of palletdockd --print-config-table -->";
  const size_t from = doc.find(begin);
  const size_t to = doc.find(end);
  if (from == std::string::npos || to == std::string::npos || to < from) return "";
  return doc.substr(from + begin.size(), to - from - begin.size());
}

// A config file setting the dotted `key` to `value` (a JSON number), with
// the settings a relation ties it to moved along, so that only the range of
// `key` is tested.
std::string ConfigSetting(const std::string& key, const std::string& value) {
  const std::map<std::string, std::string> companions = {
      // A burst is checked against 1 only while its rate is not 0.
      {"rate_limits.requests_burst", "\"requests_per_second\": 0"},
      {"rate_limits.stream_messages_burst", "\"stream_messages_per_second\": 0"},
      // All streams' image memory holds at least one session's.
      {"limits.max_session_image_bytes", "\"max_image_memory_bytes\": 1099511627776"},
      {"limits.max_image_memory_bytes", "\"max_session_image_bytes\": 1"},
      // The drift rate's gain stays below the heading's.
      {"docking.drift_gain", "\"heading_fix_gain\": 1"},
  };
  const size_t dot = key.find('.');
  std::string inner = "\"" + key.substr(dot + 1) + "\": " + value;
  if (auto it = companions.find(key); it != companions.end()) inner += ", " + it->second;
  if (dot == std::string::npos) return "{\"" + key + "\": " + value + "}";
  return "{\"" + key.substr(0, dot) + "\": {" + inner + "}}";
}

// The range cell of each config key's row of docs/operations.md
// ("limits.max_streams" -> "[1, 100000]").
std::map<std::string, std::string> DocumentedRanges() {
  std::map<std::string, std::string> ranges;
  std::stringstream rows(DocumentedTable());
  for (std::string line; std::getline(rows, line);) {
    std::vector<std::string> cells;
    std::stringstream split(line);
    for (std::string cell; std::getline(split, cell, '|');) cells.push_back(cell);
    if (cells.size() < 5 || cells[1].find('`') == std::string::npos) continue;
    const std::string key =
        cells[1].substr(cells[1].find('`') + 1, cells[1].rfind('`') - cells[1].find('`') - 1);
    ranges[key] = cells[4];
  }
  return ranges;
}

// Values at and just beyond each bound of a documented range, each with
// whether it is in the range; none for a range without bounds.
std::vector<std::pair<double, bool>> RangeProbes(const std::string& range) {
  double min = 0.0, max = 0.0;
  char open = 0, close = 0;
  if (std::sscanf(range.c_str(), " %c%lf, %lf%c", &open, &min, &max, &close) == 4 &&
      (open == '[' || open == '(')) {
    const double step = std::max(1.0, std::abs(max - min) * 1e-3);
    return {{open == '[' ? min : min + step * 1e-3, true},
            {close == ']' ? max : max - step * 1e-3, true},
            {open == '[' ? min - step : min, false},
            {close == ']' ? max + step : max, false}};
  }
  if (std::sscanf(range.c_str(), " >= %lf", &min) == 1) return {{min, true}, {min - 1.0, false}};
  if (std::sscanf(range.c_str(), " > %lf", &min) == 1) return {{min + 0.5, true}, {min, false}};
  return {};
}

std::string JsonNumber(double value) {
  char text[64];
  std::snprintf(text, sizeof(text), "%.17g", value);
  return text;
}

TEST(ServerOptionsTableTest, EveryDocumentedRangeIsTheOneEnforced) {
  // Read from the documentation (the users' contract), not the table: each
  // closed bound is accepted, the values just outside the range are errors
  // naming the key.
  int checked = 0;
  for (const auto& [key, range] : DocumentedRanges()) {
    const std::vector<std::pair<double, bool>> probes = RangeProbes(range);
    if (probes.empty()) continue;
    ++checked;
    for (const auto& [value, accepted] : probes) {
      const std::string text = JsonNumber(value);
      const std::string message = ConfigMessage(ConfigSetting(key, text));
      if (accepted)
        EXPECT_EQ(message, "ok") << key << " = " << text << " (range " << range << ")";
      else
        EXPECT_NE(message.find("typed.json: " + key + ": "), std::string::npos)
            << key << " = " << text << " (range " << range << "): " << message;
    }
  }
  EXPECT_GE(checked, 45);
}

// The config keys that set an option of core's, with the option: its range
// is declared once, in core, beside the option, and both the server's table
// and the option struct's IsValid check it.
struct CoreOptionKey {
  const char* key;
  bool integer;
  void (*set)(ServerOptions&, double);
};

const CoreOptionKey kCoreOptionKeys[] = {
    {"localizer.range_sigma", false,
     [](ServerOptions& o, double v) { o.localizer.range_sigma = v; }},
    {"localizer.max_detection_range", false,
     [](ServerOptions& o, double v) { o.localizer.max_detection_range = v; }},
    {"localizer.max_attempts", true,
     [](ServerOptions& o, double v) { o.localizer.max_attempts = static_cast<int>(v); }},
    {"planner.max_curvature", false,
     [](ServerOptions& o, double v) { o.docking.planner.limits.max_curvature = v; }},
    {"planner.max_curvature_rate", false,
     [](ServerOptions& o, double v) { o.docking.planner.limits.max_curvature_rate = v; }},
    {"docking.initial_scans", true,
     [](ServerOptions& o, double v) { o.docking.initial_scans = static_cast<int>(v); }},
    {"docking.max_localize_attempts", true,
     [](ServerOptions& o, double v) { o.docking.max_localize_attempts = static_cast<int>(v); }},
    {"docking.relocalize_period", false,
     [](ServerOptions& o, double v) { o.docking.relocalize_period = v; }},
    {"docking.near_relocalize_period", false,
     [](ServerOptions& o, double v) { o.docking.near_relocalize_period = v; }},
    {"docking.near_distance", false,
     [](ServerOptions& o, double v) { o.docking.near_distance = v; }},
    {"docking.fix_gain", false,
     [](ServerOptions& o, double v) { o.docking.fusion.position_gain = v; }},
    {"docking.heading_fix_gain", false,
     [](ServerOptions& o, double v) { o.docking.fusion.heading_gain = v; }},
    // With the heading's gain at 1, as ConfigSetting moves it along.
    {"docking.drift_gain", false,
     [](ServerOptions& o, double v) {
       o.docking.fusion.heading_gain = 1.0;
       o.docking.fusion.drift_gain = v;
     }},
    {"docking.stopping_lag", false,
     [](ServerOptions& o, double v) { o.docking.controller.stopping_lead_time = v; }},
    {"docking.standoff", false, [](ServerOptions& o, double v) { o.docking.goal.standoff = v; }},
    {"docking.final_approach_length", false,
     [](ServerOptions& o, double v) { o.docking.goal.final_approach_length = v; }},
    {"docking.lookahead", false,
     [](ServerOptions& o, double v) { o.docking.controller.lookahead = v; }},
};

TEST(ServerOptionsTableTest, TheServerTableRejectsExactlyWhatCoreRejects) {
  // The table's check alone (ApplyServerConfig, before any IsValid) against
  // core's alone (the option struct's IsValid on the value set directly), at
  // and beyond each documented bound, and for an infinity: a range copied
  // into one of them and changed in the other (core took any number of
  // search rounds, the table at most 1000) shows here.
  const std::map<std::string, std::string> documented = DocumentedRanges();
  for (const CoreOptionKey& entry : kCoreOptionKeys) {
    const auto row = documented.find(entry.key);
    ASSERT_NE(row, documented.end()) << entry.key << " has no row in docs/operations.md";
    std::vector<std::pair<double, bool>> probes = RangeProbes(row->second);
    if (probes.empty()) probes = {{-1.0, true}, {1.0, true}};  // any finite number
    if (!entry.integer) probes.push_back({std::numeric_limits<double>::infinity(), false});
    for (const auto& [value, in_range] : probes) {
      const std::string text = std::isinf(value) ? "\"Infinity\"" : JsonNumber(value);
      v1::ServerConfig config;
      ASSERT_TRUE(JsonToMessage(ConfigSetting(entry.key, text), &config).ok()) << entry.key;
      ServerOptions through_table;
      const bool table_accepts = ApplyServerConfig(config, &through_table).ok();
      ServerOptions direct;
      entry.set(direct, value);
      std::string error;
      const bool core_accepts = direct.localizer.IsValid(&error) && direct.docking.IsValid(&error);
      EXPECT_EQ(table_accepts, core_accepts)
          << entry.key << " = " << text << " (documented " << row->second << "): core says '"
          << (core_accepts ? "ok" : error) << "'";
      EXPECT_EQ(table_accepts, in_range) << entry.key << " = " << text;
    }
  }
}

TEST(ServerOptionsTableTest, OperationsDocShowsTheTable) {
  EXPECT_EQ(DocumentedTable(), ServerConfigTable())
      << "docs/operations.md's settings table differs from the one palletdockd declares: "
         "replace the lines between its <!-- palletdockd --print-config-table --> markers with "
         "the output of `build/server/palletdockd --print-config-table`";
  // Every key has its row, with the default palletdockd uses.
  for (const std::string& key : ServerConfigKeys())
    EXPECT_NE(ServerConfigTable().find("| `" + key + "` |"), std::string::npos) << key;
  EXPECT_NE(ServerConfigTable().find("| `limits.max_message_bytes` | | 16777216 (16 MiB) | "
                                     "[1024, 1073741824] bytes |"),
            std::string::npos);
}

}  // namespace
}  // namespace palletdock::server
