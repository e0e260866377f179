#include "server/server_options.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <optional>
#include <thread>
#include <type_traits>
#include <variant>

#include "core/cli/command_line.h"
#include "core/cli/flag.h"
#include "core/common/option_checks.h"
#include "palletdock/v1/server_config.pb.h"
#include "proto/convert/colour_model_adapter.h"
#include "proto/convert/json_io.h"

namespace palletdock::server {
namespace {

// A reference to one field of ServerOptions.
template <typename T>
using Ref = T& (*)(ServerOptions&);
using Field = std::variant<std::monostate, Ref<std::string>, Ref<bool>, Ref<int>, Ref<int64_t>,
                           Ref<uint64_t>, Ref<double>>;

// Where a flag's help goes in --help.
enum class Section { kGeneral, kSecurity, kRateLimits, kConnections };

// One setting of palletdockd, written once: its flag and config key, their
// help and default, and the option they set. The flags the parser takes, the
// config keys read from the --config file (through protobuf reflection on
// v1::ServerConfig) and the whole of --help are generated from kSettings.
struct Setting {
  Section section;
  const char* flag;        // "" = config file only
  const char* key;         // "" = flag only; else a field path in v1::ServerConfig
  const char* value_name;  // "" for a switch
  const char* help;        // with its unit
  Field field;             // std::monostate: handled by the parser (--config, --help)
  // Shown instead of the default value read from ServerOptions{} (nullptr:
  // that value; "": none).
  const char* default_text = nullptr;
  // Run after the setting was set from the config file.
  void (*also)(ServerOptions&) = nullptr;
};

// Captureless lambdas turned into Refs: `+[](ServerOptions& o) -> auto& {...}`.
#define PALLETDOCK_FIELD(expr)      \
  +[](ServerOptions & o) -> auto& { \
    return o.expr;                  \
  }

const Setting kSettings[] = {
    {Section::kGeneral, "listen", "listen", "HOST:PORT",
     "gRPC address (port 0 picks a free port; the address is printed as 'listening on ...'; "
     "unix:PATH for a socket)",
     PALLETDOCK_FIELD(listen)},
    {Section::kGeneral, "metrics", "metrics", "HOST:PORT",
     "Prometheus text format on http://HOST:PORT/metrics ('' disables)", PALLETDOCK_FIELD(metrics)},
    {Section::kGeneral, "fleet-page", "fleet_page", "BOOL",
     "the live fleet page on the metrics listener, http://HOST:PORT/, and its JSON, /fleet.json: "
     "true or false (false turns both off)",
     PALLETDOCK_FIELD(fleet_page)},
    {Section::kGeneral, "metrics-hosts", "metrics_hosts", "NAMES",
     "host names, comma-separated, that the metrics listener answers besides IP addresses and "
     "localhost (a request whose Host header names another gets 421: DNS rebinding)",
     PALLETDOCK_FIELD(metrics_hosts), "none"},
    {Section::kGeneral, "config", "", "FILE", "JSON config file, keys below; flags override it",
     std::monostate()},
    {Section::kGeneral, "workers", "workers", "N",
     "threads doing localizations and plans, a count in [0, 256]", PALLETDOCK_FIELD(workers),
     "0: one per core"},
    {Section::kGeneral, "queue-capacity", "queue_capacity", "N",
     "requests that may wait for a worker, a count; beyond that new requests get "
     "RESOURCE_EXHAUSTED at once",
     PALLETDOCK_FIELD(queue_capacity), "4 per worker"},
    {Section::kGeneral, "drain-seconds", "drain_seconds", "S",
     "on SIGTERM or SIGINT, seconds given to in-flight calls and streams before the server exits",
     PALLETDOCK_FIELD(drain_seconds)},
    {Section::kGeneral, "", "expensive_lane.work_units", "",
     "a Localize estimated above this many beam evaluations is expensive: it runs on the "
     "expensive lane's own threads at a lower priority (0: none is)",
     PALLETDOCK_FIELD(expensive_lane.work_units)},
    {Section::kGeneral, "", "expensive_lane.threads", "", "threads running expensive calls",
     PALLETDOCK_FIELD(expensive_lane.threads)},
    {Section::kGeneral, "", "expensive_lane.queue_capacity", "",
     "expensive calls that may wait for them; beyond that RESOURCE_EXHAUSTED at once",
     PALLETDOCK_FIELD(expensive_lane.queue_capacity)},
    {Section::kSecurity, "tls-cert", "tls.cert_file", "FILE",
     "server certificate chain (PEM): serve gRPC over TLS", PALLETDOCK_FIELD(tls.cert_file)},
    {Section::kSecurity, "tls-key", "tls.key_file", "FILE", "the certificate's private key (PEM)",
     PALLETDOCK_FIELD(tls.key_file)},
    {Section::kSecurity, "tls-client-ca", "tls.client_ca_file", "FILE",
     "CA certificates (PEM): mutual TLS, every client must present a certificate this CA "
     "signed. A certificate whose subject CN is 'truck:ID' is truck ID: its Dock streams and "
     "unary calls act for ID only (another start.truck_id gets PERMISSION_DENIED). Any other "
     "CN (a WMS) may make unary calls but may not open Dock streams.",
     PALLETDOCK_FIELD(tls.client_ca_file)},
    {Section::kSecurity, "allow-insecure-plaintext", "allow_insecure_plaintext", "",
     "serve plaintext gRPC on a non-loopback address; without it palletdockd refuses to start "
     "plaintext off loopback",
     PALLETDOCK_FIELD(allow_insecure_plaintext), ""},
    {Section::kRateLimits, "rate-limit-requests", "rate_limits.requests_per_second", "R",
     "unary calls per second of a truck certificate, and Dock stream opens per second of a truck",
     PALLETDOCK_FIELD(rate_limits.requests.per_second)},
    {Section::kRateLimits, "rate-limit-requests-burst", "rate_limits.requests_burst", "B",
     "calls at once after an idle time, a count", PALLETDOCK_FIELD(rate_limits.requests.burst)},
    {Section::kRateLimits, "rate-limit-stream-messages", "rate_limits.stream_messages_per_second",
     "R",
     "messages per second in one truck's Dock stream (13 x a truck's 25 Hz scans + 50 Hz "
     "odometry)",
     PALLETDOCK_FIELD(rate_limits.stream_messages.per_second)},
    {Section::kRateLimits, "rate-limit-stream-burst", "rate_limits.stream_messages_burst", "B",
     "stream messages at once, a count (an unpaced simulated docking; replay long logs slower "
     "or raise it)",
     PALLETDOCK_FIELD(rate_limits.stream_messages.burst)},
    {Section::kConnections, "max-connection-age", "connections.max_connection_age", "S",
     "seconds after which a connection is asked to go away, so clients reconnect and rebalance "
     "onto new pods behind a headless Service (0 = never)",
     PALLETDOCK_FIELD(connections.max_connection_age)},
    {Section::kConnections, "max-connection-age-grace", "connections.max_connection_age_grace", "S",
     "seconds calls and Dock streams on such a connection get to finish",
     PALLETDOCK_FIELD(connections.max_connection_age_grace)},
    {Section::kConnections, "keepalive-time", "connections.keepalive_time", "S",
     "seconds between pings of an idle connection (>= 1)",
     PALLETDOCK_FIELD(connections.keepalive_time)},
    {Section::kConnections, "keepalive-timeout", "connections.keepalive_timeout", "S",
     "seconds without a ping answer before the connection is closed (>= 1)",
     PALLETDOCK_FIELD(connections.keepalive_timeout)},
    {Section::kConnections, "", "connections.handshake_timeout", "S",
     "seconds a new connection has to complete its TLS handshake and send the HTTP/2 preface; "
     "one that does not is closed",
     PALLETDOCK_FIELD(connections.handshake_timeout)},
    {Section::kGeneral, "", "limits.max_message_bytes", "", "largest request message, bytes",
     PALLETDOCK_FIELD(limits.max_message_bytes)},
    {Section::kGeneral, "", "limits.max_scans_per_request", "", "scans in one Localize call",
     PALLETDOCK_FIELD(limits.max_scans_per_request)},
    {Section::kGeneral, "", "limits.max_beams_per_scan", "", "beams in one scan",
     PALLETDOCK_FIELD(limits.max_beams_per_scan)},
    {Section::kGeneral, "", "limits.max_monte_carlo_samples", "", "monte_carlo_samples of a call",
     PALLETDOCK_FIELD(limits.max_monte_carlo_samples)},
    {Section::kGeneral, "", "limits.max_streams", "", "simultaneous Dock streams",
     PALLETDOCK_FIELD(limits.max_streams)},
    {Section::kGeneral, "", "limits.max_streams_per_connection", "",
     "Dock sessions (streaming or parked) that one client connection may hold when the server "
     "does not use mutual TLS, so that one anonymous client cannot take every slot (0: no "
     "limit; raise it behind a proxy that carries many trucks on one HTTP/2 connection)",
     PALLETDOCK_FIELD(limits.max_streams_per_connection)},
    {Section::kGeneral, "", "limits.max_image_bytes", "", "image data in one Localize call, bytes",
     PALLETDOCK_FIELD(limits.max_image_bytes)},
    {Section::kGeneral, "", "limits.max_image_pixels", "", "decoded image width x height, pixels",
     PALLETDOCK_FIELD(limits.max_image_pixels)},
    {Section::kGeneral, "", "limits.max_model_blocks", "", "blocks of a model_definition",
     PALLETDOCK_FIELD(limits.max_model_blocks)},
    {Section::kGeneral, "", "limits.max_model_extent", "",
     "m, depth and width of a model_definition", PALLETDOCK_FIELD(limits.max_model_extent)},
    {Section::kGeneral, "", "limits.max_distance_field_bytes", "",
     "bytes of the distance field one model may need",
     PALLETDOCK_FIELD(limits.max_distance_field_bytes)},
    {Section::kGeneral, "", "limits.distance_field_cache_bytes", "",
     "bytes of distance fields kept for reuse, least recently used dropped beyond it",
     PALLETDOCK_FIELD(limits.distance_field_cache_bytes)},
    {Section::kGeneral, "", "limits.max_stream_image_bytes", "",
     "encoded bytes of one Dock stream image", PALLETDOCK_FIELD(limits.max_stream_image_bytes)},
    {Section::kGeneral, "", "limits.max_session_image_bytes", "",
     "bytes of decoded images one Dock session keeps",
     PALLETDOCK_FIELD(limits.max_session_image_bytes)},
    {Section::kGeneral, "", "limits.max_image_memory_bytes", "",
     "bytes of decoded Dock images of all streams; an image beyond it is dropped and counted",
     PALLETDOCK_FIELD(limits.max_image_memory_bytes)},
    {Section::kGeneral, "", "limits.max_model_name_length", "", "characters of a model name",
     PALLETDOCK_FIELD(limits.max_model_name_length)},
    {Section::kGeneral, "", "localizer.seed", "", "seed when a call gives none",
     PALLETDOCK_FIELD(localizer.seed)},
    {Section::kGeneral, "", "localizer.range_sigma", "",
     "scanner range sigma, m, when a call gives none", PALLETDOCK_FIELD(localizer.range_sigma)},
    {Section::kGeneral, "", "localizer.max_detection_range", "",
     "detection range without a prior, m", PALLETDOCK_FIELD(localizer.max_detection_range)},
    {Section::kGeneral, "", "localizer.max_attempts", "",
     "genetic-search rounds before giving up, a count", PALLETDOCK_FIELD(localizer.max_attempts)},
    {Section::kGeneral, "", "planner.max_curvature", "", "1/m, PlanPath and Dock plans",
     PALLETDOCK_FIELD(planner.limits.max_curvature)},
    {Section::kGeneral, "", "planner.max_curvature_rate", "", "1/m^2, PlanPath and Dock plans",
     PALLETDOCK_FIELD(planner.limits.max_curvature_rate)},
    {Section::kGeneral, "", "docking.initial_scans", "",
     "scans averaged for a stream's first fit, a count in [1, 100]",
     PALLETDOCK_FIELD(docking.initial_scans)},
    {Section::kGeneral, "", "docking.max_localize_attempts", "",
     "first-fit attempts before aborting, a count",
     PALLETDOCK_FIELD(docking.max_localize_attempts)},
    {Section::kGeneral, "", "docking.relocalize_period", "",
     "s between re-localizations while driving", PALLETDOCK_FIELD(docking.relocalize_period)},
    {Section::kGeneral, "", "docking.near_relocalize_period", "",
     "s between re-localizations once at most docking.near_distance of path are left",
     PALLETDOCK_FIELD(docking.near_relocalize_period)},
    {Section::kGeneral, "", "docking.near_distance", "",
     "m of path left from which docking.near_relocalize_period applies",
     PALLETDOCK_FIELD(docking.near_distance)},
    {Section::kGeneral, "", "docking.fix_gain", "",
     "share in (0, 1] of a re-localization in the position",
     PALLETDOCK_FIELD(docking.fusion.position_gain)},
    {Section::kGeneral, "", "docking.heading_fix_gain", "",
     "share in (0, 1] of a re-localization in the heading",
     PALLETDOCK_FIELD(docking.fusion.heading_gain)},
    {Section::kGeneral, "", "docking.drift_gain", "",
     "share of a re-localization in the odometry's heading drift rate (0: off; below "
     "docking.heading_fix_gain)",
     PALLETDOCK_FIELD(docking.fusion.drift_gain)},
    {Section::kGeneral, "", "docking.stopping_lag", "",
     "s the drive lags a stop, when the truck's start.vehicle.stopping_lag is unset",
     PALLETDOCK_FIELD(docking.controller.stopping_lead_time)},
    {Section::kGeneral, "", "docking.standoff", "",
     "final posture's distance before the pallet face, m", PALLETDOCK_FIELD(docking.goal.standoff)},
    {Section::kGeneral, "", "docking.final_approach_length", "", "straight final approach, m",
     PALLETDOCK_FIELD(docking.goal.final_approach_length), nullptr,
     [](ServerOptions& o) {
       o.docking.controller.final_approach_distance = o.docking.goal.final_approach_length;
     }},
    {Section::kGeneral, "", "docking.lookahead", "", "PC-Sliding lookahead, m",
     PALLETDOCK_FIELD(docking.controller.lookahead)},
    {Section::kGeneral, "dock-idle-timeout", "docking.idle_timeout", "S",
     "seconds a Dock stream may be silent (nothing read, or a write blocked) before it is "
     "cancelled and its docking aborted",
     PALLETDOCK_FIELD(dock_streams.idle_timeout)},
    {Section::kGeneral, "dock-resume-grace", "docking.resume_grace", "S",
     "seconds a Dock session whose stream broke is kept for the truck to resume it",
     PALLETDOCK_FIELD(dock_streams.resume_grace)},
    {Section::kGeneral, "", "vision.colour_model_file", "",
     "colour model JSON (docs/formats.md) for calls that send images but no colour_model",
     PALLETDOCK_FIELD(colour_model_file), "the shipped default model"},
    {Section::kGeneral, "model-file", "models.files", "FILE",
     "a site model: a pallet model JSON file (docs/formats.md; palletctl model fit writes one), "
     "read at start; calls name it by its \"name\" as they name a built-in model. Repeat the "
     "flag for more; the config key is a list, its relative paths taken from the config file's "
     "directory",
     std::monostate(), "none"},
    {Section::kGeneral, "help", "", "", "this text", std::monostate(), ""},
};

#undef PALLETDOCK_FIELD

constexpr char kSynopsis[] =
    "usage: palletdockd [--listen HOST:PORT] [--metrics HOST:PORT] [--config FILE]\n"
    "                   [--workers N] [--queue-capacity N] [--drain-seconds S]\n"
    "                   [--tls-cert FILE --tls-key FILE [--tls-client-ca FILE]]\n"
    "                   [--allow-insecure-plaintext] [rate limit and connection flags]\n"
    "\n"
    "The palletdock gRPC server (service palletdock.v1.Palletdock, standard\n"
    "grpc.health.v1 health checking and server reflection). Runs with no\n"
    "configuration: built-in pallet models and the defaults below.\n"
    "\n";

const char* const kSectionTitles[] = {
    "",
    "\nSecurity:\n",
    "\nPer-truck rate limits (token buckets; a rate of 0 disables one). Beyond them the\n"
    "call, or the Dock stream, ends with RESOURCE_EXHAUSTED naming the truck and the limit:\n",
    "\nConnections (HTTP/2):\n",
};

constexpr char kExample[] =
    "\n"
    "Example: {\"listen\": \"0.0.0.0:50051\", \"workers\": 2, \"limits\": {\"max_streams\": 60},\n"
    "          \"tls\": {\"cert_file\": \"server.pem\", \"key_file\": \"server.key\",\n"
    "                  \"client_ca_file\": \"fleet-ca.pem\"}}\n";

// The default of `setting` as --help shows it.
std::string DefaultText(const Setting& setting) {
  if (setting.default_text != nullptr) return setting.default_text;
  ServerOptions defaults;
  return std::visit(
      [&defaults](auto ref) -> std::string {
        if constexpr (std::is_same_v<decltype(ref), std::monostate>) {
          return "";
        } else {
          const auto& value = ref(defaults);
          using T = std::decay_t<decltype(value)>;
          if constexpr (std::is_same_v<T, std::string>)
            return value;
          else if constexpr (std::is_same_v<T, bool>)
            return value ? "true" : "false";
          else
            return cli::FormatNumber(static_cast<double>(value));
        }
      },
      setting.field);
}

cli::Flag FlagOf(const Setting& setting) {
  return {setting.flag, setting.value_name, setting.help, DefaultText(setting)};
}

// The flags of the table, in its order.
std::vector<cli::Flag> ServerFlags() {
  std::vector<cli::Flag> flags;
  for (const Setting& s : kSettings) {
    if (*s.flag != '\0') flags.push_back(FlagOf(s));
  }
  return flags;
}

const Setting* SettingOfFlag(const std::string& flag) {
  for (const Setting& s : kSettings) {
    if (flag == s.flag) return &s;
  }
  return nullptr;
}

// A field of a config message read generically.
using ConfigValue = std::variant<int64_t, uint64_t, double, bool, std::string>;

// The value at `path` ("limits.max_streams") of `config` when it is set.
// A path that names no field is a mistake in kSettings and aborts (the
// tests read every key).
std::optional<ConfigValue> SetValue(const google::protobuf::Message& config,
                                    const std::string& path) {
  const google::protobuf::Message* message = &config;
  size_t start = 0;
  for (;;) {
    const size_t dot = path.find('.', start);
    const std::string name = path.substr(start, dot == std::string::npos ? dot : dot - start);
    const google::protobuf::FieldDescriptor* field =
        message->GetDescriptor()->FindFieldByName(name);
    if (field == nullptr) {
      std::fprintf(stderr, "internal error: config key %s names no ServerConfig field\n",
                   path.c_str());
      std::abort();
    }
    const google::protobuf::Reflection* reflection = message->GetReflection();
    if (!reflection->HasField(*message, field)) return std::nullopt;
    if (dot != std::string::npos) {
      message = &reflection->GetMessage(*message, field);
      start = dot + 1;
      continue;
    }
    using Cpp = google::protobuf::FieldDescriptor::CppType;
    switch (field->cpp_type()) {
      case Cpp::CPPTYPE_INT32:
        return ConfigValue(int64_t{reflection->GetInt32(*message, field)});
      case Cpp::CPPTYPE_INT64:
        return ConfigValue(int64_t{reflection->GetInt64(*message, field)});
      case Cpp::CPPTYPE_UINT32:
        return ConfigValue(uint64_t{reflection->GetUInt32(*message, field)});
      case Cpp::CPPTYPE_UINT64:
        return ConfigValue(uint64_t{reflection->GetUInt64(*message, field)});
      case Cpp::CPPTYPE_DOUBLE:
        return ConfigValue(reflection->GetDouble(*message, field));
      case Cpp::CPPTYPE_BOOL:
        return ConfigValue(reflection->GetBool(*message, field));
      case Cpp::CPPTYPE_STRING:
        return ConfigValue(reflection->GetString(*message, field));
      default:
        std::fprintf(stderr, "internal error: config key %s has an unsupported type\n",
                     path.c_str());
        std::abort();
    }
  }
}

// Stores `value` in the field `ref` of `options` (the proto field's type
// fits the option's: kSettings pairs them, the tests read every key).
void Store(const Field& ref, const ConfigValue& value, ServerOptions* options) {
  std::visit(
      [options](auto r, const auto& v) {
        if constexpr (!std::is_same_v<decltype(r), std::monostate>) {
          auto& target = r(*options);
          using T = std::decay_t<decltype(target)>;
          using V = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<T, std::string> == std::is_same_v<V, std::string>)
            target = static_cast<T>(v);
        }
      },
      ref, value);
}

// Copies the set fields of the config into the options.
void ApplyConfig(const v1::ServerConfig& config, ServerOptions* options) {
  for (const Setting& s : kSettings) {
    // Keys without a field (lists) are read by ParseServerCommandLine.
    if (*s.key == '\0' || std::holds_alternative<std::monostate>(s.field)) continue;
    const std::optional<ConfigValue> value = SetValue(config, s.key);
    if (!value) continue;
    Store(s.field, *value, options);
    if (s.also != nullptr) s.also(*options);
  }
  options->docking.planner = options->planner;
}

// Sets the option of `flag` from its command-line `text`.
Status ApplyFlag(const cli::CommandLine& flags, const std::string& flag, ServerOptions* options) {
  const Setting* setting = SettingOfFlag(flag);
  if (setting == nullptr) return Status::Ok();
  const std::string text = flags.Value(flag).value_or("");
  Status status = Status::Ok();
  std::visit(
      [&](auto ref) {
        if constexpr (!std::is_same_v<decltype(ref), std::monostate>) {
          auto& target = ref(*options);
          using T = std::decay_t<decltype(target)>;
          if constexpr (std::is_same_v<T, std::string>) {
            target = text;
          } else if constexpr (std::is_same_v<T, bool>) {
            if (*setting->value_name == '\0')
              target = true;  // a switch
            else if (text == "true" || text == "false")
              target = text == "true";  // --fleet-page=false
            else
              status =
                  Status::InvalidArgument("--" + flag + ": '" + text + "' is not true or false");
          } else if constexpr (std::is_same_v<T, double>) {
            const StatusOr<double> v = flags.Double(flag, target);
            if (v.ok())
              target = *v;
            else
              status = v.status();
          } else {
            const StatusOr<long long> v = flags.Integer(flag, 0);
            if (!v.ok()) {
              status = v.status();
            } else if (*v < -1000000000LL || *v > 1000000000LL ||
                       *v < static_cast<long long>(std::numeric_limits<T>::min())) {
              status = Status::InvalidArgument("--" + flag + ": '" + text + "' is out of range");
            } else {
              target = static_cast<T>(*v);
            }
          }
        }
      },
      setting->field);
  return status;
}

}  // namespace

bool RequestLimits::IsValid(std::string* error) const {
  if (max_message_bytes < 1024)
    return OptionError(error, "limits.max_message_bytes: must be >= 1024");
  if (max_scans_per_request < 1)
    return OptionError(error, "limits.max_scans_per_request: must be >= 1");
  if (max_beams_per_scan < 2) return OptionError(error, "limits.max_beams_per_scan: must be >= 2");
  if (max_monte_carlo_samples < 2)
    return OptionError(error, "limits.max_monte_carlo_samples: must be >= 2");
  if (max_streams < 1) return OptionError(error, "limits.max_streams: must be >= 1");
  if (max_streams_per_connection < 0)
    return OptionError(error, "limits.max_streams_per_connection: must be >= 0");
  if (max_image_bytes < 1) return OptionError(error, "limits.max_image_bytes: must be >= 1");
  if (max_image_pixels < 1) return OptionError(error, "limits.max_image_pixels: must be >= 1");
  if (max_model_blocks < 1 || max_model_blocks > 10000)
    return OptionError(error, "limits.max_model_blocks: must be in [1, 10000]");
  if (!(std::isfinite(max_model_extent) && max_model_extent > 0.0 && max_model_extent <= 20.0))
    return OptionError(error, "limits.max_model_extent: must be in (0, 20] m");
  if (max_distance_field_bytes < (64 << 10))
    return OptionError(error, "limits.max_distance_field_bytes: must be >= 65536");
  if (distance_field_cache_bytes < 0)
    return OptionError(error, "limits.distance_field_cache_bytes: must be >= 0 (0 keeps none)");
  if (max_stream_image_bytes < 1)
    return OptionError(error, "limits.max_stream_image_bytes: must be >= 1");
  if (max_session_image_bytes < 1)
    return OptionError(error, "limits.max_session_image_bytes: must be >= 1");
  if (max_image_memory_bytes < max_session_image_bytes)
    return OptionError(error,
                       "limits.max_image_memory_bytes: must be >= limits.max_session_image_bytes");
  if (max_model_name_length < 8 || max_model_name_length > 4096)
    return OptionError(error, "limits.max_model_name_length: must be in [8, 4096]");
  return true;
}

bool CheckListenAddress(const std::string& address, const std::string& field, bool allow_unix,
                        std::string* error) {
  const std::string what = field + ": '" + address + "'";
  if (address.empty()) return OptionError(error, field + ": empty; give HOST:PORT");
  if (allow_unix && (address.rfind("unix:", 0) == 0 || address.rfind("unix-abstract:", 0) == 0))
    return address.find(':') + 1 < address.size() ||
           OptionError(error, what + " names no socket path");
  std::string host, port;
  if (address[0] == '[') {
    const size_t close = address.find(']');
    if (close == std::string::npos) return OptionError(error, what + " has '[' but no ']'");
    host = address.substr(0, close + 1);
    if (close + 1 >= address.size() || address[close + 1] != ':')
      return OptionError(error, what + " has no port; give [V6]:PORT (port 0 picks a free one)");
    port = address.substr(close + 2);
  } else {
    const size_t colon = address.rfind(':');
    if (colon == std::string::npos)
      return OptionError(error, what + " has no port; give HOST:PORT (port 0 picks a free one)");
    host = address.substr(0, colon);
    port = address.substr(colon + 1);
    if (host.find(':') != std::string::npos)
      return OptionError(error, what + ": write an IPv6 host in brackets, [V6]:PORT");
  }
  if (host.empty() || host == "[]")
    return OptionError(error,
                       what + " has no host; give HOST:PORT (0.0.0.0:PORT for every interface)");
  for (char c : host) {
    if (std::isspace(static_cast<unsigned char>(c)) || !std::isprint(static_cast<unsigned char>(c)))
      return OptionError(error, field + ": the host holds spaces or control characters");
  }
  if (port.empty() || port.size() > 5 ||
      port.find_first_not_of("0123456789") != std::string::npos || std::stoi(port) > 65535)
    return OptionError(error, what + ": the port must be a number in [0, 65535]");
  return true;
}

bool IsLoopbackAddress(const std::string& listen) {
  if (listen.rfind("unix:", 0) == 0 || listen.rfind("unix-abstract:", 0) == 0) return true;
  const size_t colon = listen.rfind(':');
  const std::string host = colon == std::string::npos ? listen : listen.substr(0, colon);
  if (host == "localhost" || host == "[::1]") return true;
  // 127.0.0.0/8, written as a dotted quad.
  if (host.rfind("127.", 0) != 0) return false;
  int dots = 0;
  for (char ch : host) {
    if (ch == '.')
      ++dots;
    else if (ch < '0' || ch > '9')
      return false;
  }
  return dots == 3;
}

int ServerOptions::EffectiveWorkers() const {
  if (workers > 0) return workers;
  const unsigned cores = std::thread::hardware_concurrency();
  return cores > 0 ? static_cast<int>(cores) : 1;
}

int ServerOptions::EffectiveQueueCapacity() const {
  return queue_capacity >= 0 ? queue_capacity : 4 * EffectiveWorkers();
}

bool ServerOptions::IsValid(std::string* error) const {
  if (!CheckListenAddress(listen, "listen (--listen)", true, error)) return false;
  if (!metrics.empty() && !CheckListenAddress(metrics, "metrics (--metrics)", false, error))
    return false;
  if (workers < 0 || workers > 256) return OptionError(error, "workers: must be in [0, 256]");
  if (queue_capacity < -1 || queue_capacity > 100000)
    return OptionError(error, "queue_capacity: must be in [0, 100000]");
  if (!(std::isfinite(drain_seconds) && drain_seconds >= 0.0))
    return OptionError(error, "drain_seconds: must be >= 0");
  if (!(std::isfinite(expensive_lane.work_units) && expensive_lane.work_units >= 0.0))
    return OptionError(error, "expensive_lane.work_units: must be >= 0");
  if (expensive_lane.threads < 1 || expensive_lane.threads > 256)
    return OptionError(error, "expensive_lane.threads: must be in [1, 256]");
  if (expensive_lane.queue_capacity < 0 || expensive_lane.queue_capacity > 100000)
    return OptionError(error, "expensive_lane.queue_capacity: must be in [0, 100000]");
  if (tls.enabled() != !tls.key_file.empty())
    return OptionError(error, tls.enabled()
                                  ? "tls.key_file (--tls-key): missing; tls.cert_file needs it"
                                  : "tls.cert_file (--tls-cert): missing; tls.key_file needs it");
  if (tls.mutual() && !tls.enabled())
    return OptionError(error,
                       "tls.client_ca_file (--tls-client-ca): mutual TLS needs tls.cert_file and "
                       "tls.key_file (--tls-cert, --tls-key) too");
  if (!tls.enabled() && !allow_insecure_plaintext && !IsLoopbackAddress(listen))
    return OptionError(error,
                       "listen: " + listen +
                           " is not a loopback address and TLS is off: give tls.cert_file and "
                           "tls.key_file (--tls-cert, --tls-key), or allow_insecure_plaintext "
                           "(--allow-insecure-plaintext) on a network you trust");
  for (const auto& [name, limit] :
       {std::pair<const char*, RateLimit>{"requests", rate_limits.requests},
        {"stream_messages", rate_limits.stream_messages}}) {
    if (!(std::isfinite(limit.per_second) && limit.per_second >= 0.0))
      return OptionError(error, std::string("rate_limits.") + name + "_per_second: must be >= 0");
    if (limit.enabled() && !(std::isfinite(limit.burst) && limit.burst >= 1.0))
      return OptionError(error, std::string("rate_limits.") + name + "_burst: must be >= 1");
  }
  for (const auto& [name, seconds] :
       {std::pair<const char*, double>{"max_connection_age", connections.max_connection_age},
        {"max_connection_age_grace", connections.max_connection_age_grace},
        {"keepalive_time", connections.keepalive_time},
        {"keepalive_timeout", connections.keepalive_timeout},
        {"handshake_timeout", connections.handshake_timeout}}) {
    // gRPC takes milliseconds in an int.
    if (!(std::isfinite(seconds) && seconds >= 0.0 && seconds <= 2e6))
      return OptionError(error, std::string("connections.") + name + ": must be in [0, 2000000] s");
  }
  if (connections.handshake_timeout < 0.1)
    return OptionError(error, "connections.handshake_timeout: must be >= 0.1 s");
  if (connections.keepalive_time < 1.0 || connections.keepalive_timeout < 1.0)
    return OptionError(error, "connections.keepalive_time, keepalive_timeout: must be >= 1 s");
  std::string sub;
  if (!limits.IsValid(error)) return false;
  if (!localizer.IsValid(&sub)) return OptionError(error, "localizer." + sub);
  if (!planner.IsValid(&sub)) return OptionError(error, "planner." + sub);
  if (!dock_streams.IsValid(error)) return false;
  return docking.IsValid(error);
}

bool DockStreamOptions::IsValid(std::string* error) const {
  if (!(std::isfinite(resume_grace) && resume_grace >= 0.0 && resume_grace <= 3600.0))
    return OptionError(error, "docking.resume_grace: must be in [0, 3600] seconds");
  if (!(std::isfinite(idle_timeout) && idle_timeout >= 0.1 && idle_timeout <= 3600.0))
    return OptionError(error, "docking.idle_timeout: must be in [0.1, 3600] seconds");
  return true;
}

StatusOr<ServerCommandLine> ParseServerCommandLine(const std::vector<std::string>& args) {
  ServerCommandLine result;
  std::vector<std::string> spelled = args;
  for (std::string& arg : spelled) {
    if (arg == "-h") arg = "--help";
  }
  StatusOr<cli::CommandLine> flags =
      cli::CommandLine::Parse(spelled, ServerFlags(), /*stop_at_help=*/true);
  if (!flags.ok()) return flags.status();
  if (flags->Has("help")) {
    result.help = true;
    return result;
  }
  if (!flags->positional().empty())
    return Status::InvalidArgument("unexpected argument '" + flags->positional().front() + "'");
  ServerOptions& options = result.options;
  options.docking.planner = options.planner;
  for (const std::string& file : flags->Values("config")) {
    v1::ServerConfig config;
    if (Status s = ReadJsonFile(file, &config); !s.ok()) {
      // The config's keys are documented with the server, not the file formats.
      std::string message = s.message();
      const std::string formats = "see docs/formats.md for the fields of this file";
      if (const size_t at = message.find(formats); at != std::string::npos)
        message.replace(at, formats.size(),
                        "palletdockd --help and docs/operations.md list the config keys");
      return Status(s.code(), message);
    }
    ApplyConfig(config, &options);
    if (config.vision().has_colour_model_file()) {
      StatusOr<ColourModel> colour = ReadColourModelFile(options.colour_model_file);
      if (!colour.ok())
        return colour.status().WithContext("vision.colour_model_file").WithContext(file);
      options.colour_model = std::move(colour).value();
    }
    for (int i = 0; i < config.models().files_size(); ++i) {
      std::filesystem::path path(config.models().files(i));
      if (path.is_relative()) path = std::filesystem::path(file).parent_path() / path;
      if (Status s = AddSiteModel(path.string(), &options.site_models); !s.ok())
        return s.WithContext("models.files[" + std::to_string(i) + "]").WithContext(file);
      options.model_files.push_back(path.string());
    }
  }
  for (const cli::Flag& flag : ServerFlags()) {
    if (!flags->Has(flag.name)) continue;
    PALLETDOCK_RETURN_IF_ERROR(ApplyFlag(*flags, flag.name, &options));
  }
  for (const std::string& path : flags->Values("model-file")) {
    if (Status s = AddSiteModel(path, &options.site_models); !s.ok())
      return s.WithContext("--model-file");
    options.model_files.push_back(path);
  }
  if (std::string error; !options.IsValid(&error)) return Status::InvalidArgument(error);
  return result;
}

std::string ServerUsage() {
  std::string usage = kSynopsis;
  for (const Section section :
       {Section::kGeneral, Section::kSecurity, Section::kRateLimits, Section::kConnections}) {
    std::vector<cli::Flag> flags;
    for (const Setting& s : kSettings) {
      if (s.section == section && *s.flag != '\0') flags.push_back(FlagOf(s));
    }
    usage += kSectionTitles[static_cast<int>(section)] + cli::FlagHelp(flags, 92, 34);
  }
  usage +=
      "\nConfig file keys (palletdock.v1.ServerConfig in protobuf's JSON mapping; every\n"
      "key optional, unknown keys are an error):\n";
  constexpr int kColumn = 42;
  for (const Setting& s : kSettings) {
    if (*s.key == '\0') continue;
    std::string line = std::string("  ") + s.key;
    line += std::string(std::max<int>(2, kColumn - static_cast<int>(line.size())), ' ');
    std::string help = *s.flag != '\0' ? std::string("as --") + s.flag : std::string(s.help);
    if (*s.flag == '\0' && !DefaultText(s).empty()) help += cli::DefaultNote(DefaultText(s));
    usage += line + cli::Wrap(help, static_cast<int>(line.size()), kColumn, 92) + "\n";
  }
  return usage + kExample;
}

std::vector<std::string> ServerConfigKeys() {
  std::vector<std::string> keys;
  for (const Setting& s : kSettings) {
    if (*s.key != '\0') keys.push_back(s.key);
  }
  return keys;
}

std::string ServerConfigDefault(const std::string& key) {
  for (const Setting& s : kSettings) {
    if (key == s.key) return DefaultText(s);
  }
  return "";
}

}  // namespace palletdock::server
