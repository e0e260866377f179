#include "server/server_settings.h"

#include <google/protobuf/struct.pb.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <type_traits>
#include <variant>

#include "core/common/number_text.h"
#include "core/common/option_range.h"
#include "palletdock/v1/server_config.pb.h"
#include "proto/convert/json_io.h"

namespace palletdock::server {
namespace {

// The option a setting sets: a function returning a reference to one member
// of ServerOptions, generated from a chain of member pointers
// (&Option<&ServerOptions::limits, &RequestLimits::max_streams>), so that a
// misspelt member does not compile and the option's type is the setting's.
template <typename T>
using OptionRef = T& (*)(ServerOptions&);
using OptionField =
    std::variant<std::monostate, OptionRef<std::string>, OptionRef<bool>, OptionRef<int>,
                 OptionRef<int64_t>, OptionRef<uint64_t>, OptionRef<double>>;

template <typename T>
T& Follow(T& value) {
  return value;
}
template <typename T, typename Member, typename... Rest>
auto& Follow(T& value, Member member, Rest... rest) {
  return Follow(value.*member, rest...);
}
template <auto... Members>
auto& Option(ServerOptions& options) {
  return Follow(options, Members...);
}

// How a setting's value is read from a parsed config file: a function
// generated from the ServerConfig field of the key's name (PALLETDOCK_KEY
// below), so a key that names no field does not compile and the value comes
// with the field's type. Empty when the key is not set.
template <typename T>
using ConfigRead = std::optional<T> (*)(const v1::ServerConfig&);
using ConfigReader =
    std::variant<std::monostate, ConfigRead<std::string>, ConfigRead<bool>, ConfigRead<int64_t>,
                 ConfigRead<uint64_t>, ConfigRead<double>, ConfigRead<std::vector<std::string>>>;

std::optional<int64_t> Read(bool has, int32_t v) {
  return has ? std::optional<int64_t>(v) : std::nullopt;
}
std::optional<int64_t> Read(bool has, int64_t v) {
  return has ? std::optional<int64_t>(v) : std::nullopt;
}
std::optional<uint64_t> Read(bool has, uint64_t v) {
  return has ? std::optional<uint64_t>(v) : std::nullopt;
}
std::optional<double> Read(bool has, double v) {
  return has ? std::optional<double>(v) : std::nullopt;
}
std::optional<bool> Read(bool has, bool v) { return has ? std::optional<bool>(v) : std::nullopt; }
std::optional<std::string> Read(bool has, const std::string& v) {
  return has ? std::optional<std::string>(v) : std::nullopt;
}
std::optional<std::vector<std::string>> Read(
    const google::protobuf::RepeatedPtrField<std::string>& list) {
  if (list.empty()) return std::nullopt;
  return std::vector<std::string>(list.begin(), list.end());
}

// A config key: its dotted path and its reader.
struct ConfigKey {
  const char* path;
  ConfigReader read;
};

constexpr ConfigKey kNoKey{"", std::monostate()};

// `field` of ServerConfig, or `field` of its message field `message`.
// clang-format off
#define PALLETDOCK_KEY(field)                                                      \
  ConfigKey{#field, +[](const v1::ServerConfig& c) {                               \
    return Read(c.has_##field(), c.field());                                       \
  }}
#define PALLETDOCK_NESTED_KEY(message, field)                                      \
  ConfigKey{#message "." #field, +[](const v1::ServerConfig& c) {                  \
    return Read(c.has_##message() && c.message().has_##field(), c.message().field()); \
  }}
#define PALLETDOCK_LIST_KEY(message, field)                                        \
  ConfigKey{#message "." #field, +[](const v1::ServerConfig& c) {                  \
    return Read(c.message().field());                                              \
  }}
// clang-format on

// Where a flag's help goes in --help.
enum class Section { kGeneral, kSecurity, kRateLimits, kConnections };

// One setting of palletdockd, declared once.
struct Setting {
  Section section;
  const char* flag;        // "" = config file only
  ConfigKey key;           // kNoKey = flag only
  const char* value_name;  // "" for a switch
  // What it does, in Markdown for docs/operations.md (`code` and
  // [links](#anchor) print as plain text in --help); the range, unit and
  // default are added from the fields below.
  const char* help;
  OptionField option;  // std::monostate: handled by the parser (--config, --help, lists)
  // A core option's range is the one declared next to it
  // (LocalizerOptions::kMaxAttemptsRange), not a copy of its numbers.
  OptionRange range = OptionRange::Any();
  // Shown instead of the default read from ServerOptions{} (nullptr: that
  // value; "": none).
  const char* default_text = nullptr;
};

constexpr Setting kSettings[] = {
    {Section::kGeneral, "listen", PALLETDOCK_KEY(listen), "HOST:PORT",
     "gRPC address; port 0 picks a free port (printed at start as 'listening on ...'); "
     "`unix:PATH` for a socket",
     &Option<&ServerOptions::listen>},
    {Section::kGeneral, "metrics", PALLETDOCK_KEY(metrics), "HOST:PORT",
     "Prometheus text format on `http://HOST:PORT/metrics`; `\"\"` disables it",
     &Option<&ServerOptions::metrics>},
    {Section::kGeneral, "fleet-page", PALLETDOCK_KEY(fleet_page), "BOOL",
     "the live fleet page (`/`, `/fleet.json`) on the metrics listener: true or false "
     "(false turns both off; see [Fleet page](#fleet-page))",
     &Option<&ServerOptions::fleet_page>},
    {Section::kGeneral, "metrics-hosts", PALLETDOCK_KEY(metrics_hosts), "NAMES",
     "host names, comma-separated, the metrics listener answers besides IP addresses and "
     "`localhost`: a request whose `Host` header names another gets `421` (a web page cannot "
     "read `/fleet.json` by DNS rebinding); e.g. `palletdock.example.com` when Prometheus "
     "scrapes by name",
     &Option<&ServerOptions::metrics_hosts>, OptionRange::Any(), "none"},
    {Section::kGeneral, "config", kNoKey, "FILE",
     "the JSON config file (keys below); flags override it", std::monostate()},
    {Section::kGeneral, "workers", PALLETDOCK_KEY(workers), "N",
     "threads doing localizations and plans", &Option<&ServerOptions::workers>,
     OptionRange::In(0, 256), "0: one per core"},
    {Section::kGeneral, "queue-capacity", PALLETDOCK_KEY(queue_capacity), "N",
     "calls that may wait for a worker (-1: 4 per worker); beyond it a new call gets "
     "`RESOURCE_EXHAUSTED` at once",
     &Option<&ServerOptions::queue_capacity>, OptionRange::In(-1, 100000), "4 per worker"},
    {Section::kGeneral, "", PALLETDOCK_NESTED_KEY(expensive_lane, work_units), "",
     "a Localize call whose estimated work exceeds this many beam evaluations is expensive and "
     "runs on the expensive lane's own threads at a lower priority (see \"Isolation between "
     "clients\"); 0: none is",
     &Option<&ServerOptions::expensive_lane, &ExpensiveLaneOptions::work_units>,
     OptionRange::AtLeast(0)},
    {Section::kGeneral, "", PALLETDOCK_NESTED_KEY(expensive_lane, threads), "",
     "threads of the expensive lane",
     &Option<&ServerOptions::expensive_lane, &ExpensiveLaneOptions::threads>,
     OptionRange::In(1, 256)},
    {Section::kGeneral, "", PALLETDOCK_NESTED_KEY(expensive_lane, queue_capacity), "",
     "expensive calls that may wait for them; beyond it `RESOURCE_EXHAUSTED` at once",
     &Option<&ServerOptions::expensive_lane, &ExpensiveLaneOptions::queue_capacity>,
     OptionRange::In(0, 100000)},
    {Section::kGeneral, "drain-seconds", PALLETDOCK_KEY(drain_seconds), "S",
     "on SIGTERM or SIGINT, time given to calls and streams in flight before the server exits",
     &Option<&ServerOptions::drain_seconds>, OptionRange::AtLeast(0, "s")},
    {Section::kSecurity, "tls-cert", PALLETDOCK_NESTED_KEY(tls, cert_file), "FILE",
     "server certificate chain (PEM): serve gRPC over TLS",
     &Option<&ServerOptions::tls, &TlsOptions::cert_file>},
    {Section::kSecurity, "tls-key", PALLETDOCK_NESTED_KEY(tls, key_file), "FILE",
     "its private key (PEM)", &Option<&ServerOptions::tls, &TlsOptions::key_file>},
    {Section::kSecurity, "tls-client-ca", PALLETDOCK_NESTED_KEY(tls, client_ca_file), "FILE",
     "CA certificates (PEM): mutual TLS, every client must present a certificate this CA "
     "signed. A certificate whose subject CN is `truck:ID` is truck ID: its Dock streams and "
     "unary calls act for ID only (another `start.truck_id` gets `PERMISSION_DENIED`). Any "
     "other CN (a WMS) may make unary calls but may not open Dock streams",
     &Option<&ServerOptions::tls, &TlsOptions::client_ca_file>},
    {Section::kSecurity, "allow-insecure-plaintext", PALLETDOCK_KEY(allow_insecure_plaintext), "",
     "serve plaintext gRPC on an address other than loopback; without it palletdockd refuses "
     "to start plaintext off loopback",
     &Option<&ServerOptions::allow_insecure_plaintext>},
    {Section::kRateLimits, "rate-limit-requests",
     PALLETDOCK_NESTED_KEY(rate_limits, requests_per_second), "R",
     "unary calls per second of a truck certificate, and Dock stream opens per second of a truck "
     "(0: no limit)",
     &Option<&ServerOptions::rate_limits, &RateLimitOptions::requests, &RateLimit::per_second>,
     OptionRange::AtLeast(0)},
    {Section::kRateLimits, "rate-limit-requests-burst",
     PALLETDOCK_NESTED_KEY(rate_limits, requests_burst), "B",
     "calls at once after an idle time (at least 1 when the rate is not 0)",
     &Option<&ServerOptions::rate_limits, &RateLimitOptions::requests, &RateLimit::burst>,
     OptionRange::AtLeast(0)},
    {Section::kRateLimits, "rate-limit-stream-messages",
     PALLETDOCK_NESTED_KEY(rate_limits, stream_messages_per_second), "R",
     "messages per second in one truck's Dock stream (13 x a truck's 25 Hz scans + 50 Hz "
     "odometry; 0: no limit)",
     &Option<&ServerOptions::rate_limits, &RateLimitOptions::stream_messages,
             &RateLimit::per_second>,
     OptionRange::AtLeast(0)},
    {Section::kRateLimits, "rate-limit-stream-burst",
     PALLETDOCK_NESTED_KEY(rate_limits, stream_messages_burst), "B",
     "stream messages at once (an unpaced simulated docking; replay long logs slower or raise "
     "it; at least 1 when the rate is not 0)",
     &Option<&ServerOptions::rate_limits, &RateLimitOptions::stream_messages, &RateLimit::burst>,
     OptionRange::AtLeast(0)},
    {Section::kConnections, "max-connection-age",
     PALLETDOCK_NESTED_KEY(connections, max_connection_age), "S",
     "connections older than this are asked to go away, so clients reconnect and rebalance onto "
     "new pods behind a headless Service; 0: never",
     &Option<&ServerOptions::connections, &ConnectionOptions::max_connection_age>,
     OptionRange::In(0, 2e6, "s")},
    {Section::kConnections, "max-connection-age-grace",
     PALLETDOCK_NESTED_KEY(connections, max_connection_age_grace), "S",
     "calls and Dock streams on such a connection get this long to finish",
     &Option<&ServerOptions::connections, &ConnectionOptions::max_connection_age_grace>,
     OptionRange::In(0, 2e6, "s")},
    {Section::kConnections, "keepalive-time", PALLETDOCK_NESTED_KEY(connections, keepalive_time),
     "S", "ping an idle connection this often",
     &Option<&ServerOptions::connections, &ConnectionOptions::keepalive_time>,
     OptionRange::In(1, 2e6, "s")},
    {Section::kConnections, "keepalive-timeout",
     PALLETDOCK_NESTED_KEY(connections, keepalive_timeout), "S",
     "close a connection when a ping gets no answer this long",
     &Option<&ServerOptions::connections, &ConnectionOptions::keepalive_timeout>,
     OptionRange::In(1, 2e6, "s")},
    {Section::kConnections, "", PALLETDOCK_NESTED_KEY(connections, handshake_timeout), "",
     "a new connection that has not finished its TLS handshake and sent the HTTP/2 preface "
     "within this time is closed",
     &Option<&ServerOptions::connections, &ConnectionOptions::handshake_timeout>,
     OptionRange::In(0.1, 2e6, "s")},
    {Section::kGeneral, "", PALLETDOCK_NESTED_KEY(limits, max_message_bytes), "",
     "largest request message", &Option<&ServerOptions::limits, &RequestLimits::max_message_bytes>,
     OptionRange::In(1024, 1 << 30, "bytes")},
    {Section::kGeneral, "", PALLETDOCK_NESTED_KEY(limits, max_scans_per_request), "",
     "scans in one Localize call",
     &Option<&ServerOptions::limits, &RequestLimits::max_scans_per_request>,
     OptionRange::In(1, 100000)},
    {Section::kGeneral, "", PALLETDOCK_NESTED_KEY(limits, max_beams_per_scan), "",
     "beams in one scan", &Option<&ServerOptions::limits, &RequestLimits::max_beams_per_scan>,
     OptionRange::In(2, 1000000)},
    {Section::kGeneral, "", PALLETDOCK_NESTED_KEY(limits, max_monte_carlo_samples), "",
     "`monte_carlo_samples` of a call",
     &Option<&ServerOptions::limits, &RequestLimits::max_monte_carlo_samples>,
     OptionRange::In(2, 1000000)},
    {Section::kGeneral, "", PALLETDOCK_NESTED_KEY(limits, max_streams), "",
     "simultaneous Dock streams", &Option<&ServerOptions::limits, &RequestLimits::max_streams>,
     OptionRange::In(1, 100000)},
    {Section::kGeneral, "", PALLETDOCK_NESTED_KEY(limits, max_streams_per_connection), "",
     "Dock sessions (streaming or parked) one client connection may hold when the server runs "
     "without mutual TLS; beyond it `RESOURCE_EXHAUSTED` \"too many Dock streams on this "
     "connection\" (a truck needs one). 0: no limit; raise it behind a proxy that carries many "
     "trucks on one HTTP/2 connection",
     &Option<&ServerOptions::limits, &RequestLimits::max_streams_per_connection>,
     OptionRange::In(0, 100000)},
    {Section::kGeneral, "", PALLETDOCK_NESTED_KEY(limits, max_image_bytes), "",
     "image data in one call", &Option<&ServerOptions::limits, &RequestLimits::max_image_bytes>,
     OptionRange::In(1, 1 << 30, "bytes")},
    {Section::kGeneral, "", PALLETDOCK_NESTED_KEY(limits, max_image_pixels), "",
     "decoded width x height, checked on the header before decoding",
     &Option<&ServerOptions::limits, &RequestLimits::max_image_pixels>,
     OptionRange::In(1, 1 << 30, "pixels")},
    {Section::kGeneral, "", PALLETDOCK_NESTED_KEY(limits, max_model_blocks), "",
     "blocks of a `model_definition` (Localize and Dock `start`); checked first, since a "
     "model's overlap check is quadratic in its blocks",
     &Option<&ServerOptions::limits, &RequestLimits::max_model_blocks>, OptionRange::In(1, 10000)},
    {Section::kGeneral, "", PALLETDOCK_NESTED_KEY(limits, max_model_extent), "",
     "depth and width of a `model_definition`'s bounding box",
     &Option<&ServerOptions::limits, &RequestLimits::max_model_extent>,
     OptionRange::AboveUpTo(0, 20, "m")},
    {Section::kGeneral, "", PALLETDOCK_NESTED_KEY(limits, max_distance_field_bytes), "",
     "the distance field a localization on a `model_definition` would build (16 bytes per 1 cm "
     "cell over the model plus 0.3 m on each side; a 3 x 3 m model needs about 2 MB)",
     &Option<&ServerOptions::limits, &RequestLimits::max_distance_field_bytes>,
     OptionRange::In(64 << 10, std::numeric_limits<int>::max(), "bytes")},
    {Section::kGeneral, "", PALLETDOCK_NESTED_KEY(limits, max_model_name_length), "",
     "characters of a `model_definition.name` (model names and error messages echoed back are "
     "cut to it)",
     &Option<&ServerOptions::limits, &RequestLimits::max_model_name_length>,
     OptionRange::In(8, 4096)},
    {Section::kGeneral, "", PALLETDOCK_NESTED_KEY(limits, distance_field_cache_bytes), "",
     "distance fields kept for reuse, all models together, least recently used dropped beyond "
     "it; 0 keeps none",
     &Option<&ServerOptions::limits, &RequestLimits::distance_field_cache_bytes>,
     OptionRange::In(0, 1LL << 40, "bytes")},
    {Section::kGeneral, "", PALLETDOCK_NESTED_KEY(limits, max_stream_image_bytes), "",
     "encoded bytes of one Dock stream image (`image.image.data`)",
     &Option<&ServerOptions::limits, &RequestLimits::max_stream_image_bytes>,
     OptionRange::In(1, 1 << 30, "bytes")},
    {Section::kGeneral, "", PALLETDOCK_NESTED_KEY(limits, max_session_image_bytes), "",
     "decoded image bytes one Dock session keeps (width x height x 3 per image); a "
     "`start.calibration` whose one image would not fit is refused at `start`",
     &Option<&ServerOptions::limits, &RequestLimits::max_session_image_bytes>,
     OptionRange::In(1, 1LL << 40, "bytes")},
    {Section::kGeneral, "", PALLETDOCK_NESTED_KEY(limits, max_image_memory_bytes), "",
     "decoded Dock stream images of all streams together; an image beyond it is dropped and "
     "counted; at least `limits.max_session_image_bytes`",
     &Option<&ServerOptions::limits, &RequestLimits::max_image_memory_bytes>,
     OptionRange::In(1, 1LL << 40, "bytes")},
    {Section::kGeneral, "model-file", PALLETDOCK_LIST_KEY(models, files), "FILE",
     "site models: pallet model files ([formats.md](formats.md#pallet-model-json); `palletctl "
     "model fit` writes one), read and validated at start. A call names one by the model's "
     "`name` in `request.model` or `start.model`, as it names a built-in model (`palletctl "
     "localize --server --model NAME`). Repeat the flag for more; in the config file a list "
     "(`{\"models\": {\"files\": [\"site.json\"]}}`), its relative paths taken from the config "
     "file's directory; the flag's from the working directory; flags add to the file's. A name "
     "that is a built-in model's or another site model's stops the server at start "
     "(`config.json: models.files[0]: site.json: name: ...`)",
     std::monostate(), OptionRange::Any(), "none"},
    {Section::kGeneral, "", PALLETDOCK_NESTED_KEY(vision, colour_model_file), "",
     "a colour model file ([formats.md](formats.md#colour-model-json)) for every call and Dock "
     "stream that sends images but no model of its own; read and validated at start",
     &Option<&ServerOptions::colour_model_file>, OptionRange::Any(), "the shipped model"},
    {Section::kGeneral, "", PALLETDOCK_NESTED_KEY(localizer, seed), "",
     "seed when a call gives none", &Option<&ServerOptions::localizer, &LocalizerOptions::seed>},
    {Section::kGeneral, "", PALLETDOCK_NESTED_KEY(localizer, range_sigma), "",
     "scanner range sigma when a call gives none",
     &Option<&ServerOptions::localizer, &LocalizerOptions::range_sigma>,
     LocalizerOptions::kRangeSigmaRange},
    {Section::kGeneral, "", PALLETDOCK_NESTED_KEY(localizer, max_detection_range), "",
     "detection range without a prior",
     &Option<&ServerOptions::localizer, &LocalizerOptions::max_detection_range>,
     LocalizerOptions::kMaxDetectionRangeRange},
    {Section::kGeneral, "", PALLETDOCK_NESTED_KEY(localizer, max_attempts), "",
     "genetic-search rounds before giving up",
     &Option<&ServerOptions::localizer, &LocalizerOptions::max_attempts>,
     LocalizerOptions::kMaxAttemptsRange},
    {Section::kGeneral, "", PALLETDOCK_NESTED_KEY(planner, max_curvature), "",
     "largest curvature of PlanPath and Dock plans",
     &Option<&ServerOptions::docking, &DockingSessionOptions::planner, &PathSolverOptions::limits,
             &VehicleLimits::max_curvature>,
     VehicleLimits::kMaxCurvatureRange},
    {Section::kGeneral, "", PALLETDOCK_NESTED_KEY(planner, max_curvature_rate), "",
     "largest curvature rate of PlanPath and Dock plans",
     &Option<&ServerOptions::docking, &DockingSessionOptions::planner, &PathSolverOptions::limits,
             &VehicleLimits::max_curvature_rate>,
     VehicleLimits::kMaxCurvatureRateRange},
    {Section::kGeneral, "", PALLETDOCK_NESTED_KEY(docking, initial_scans), "",
     "scans averaged for a stream's first fit",
     &Option<&ServerOptions::docking, &DockingSessionOptions::initial_scans>,
     DockingSessionOptions::kInitialScansRange},
    {Section::kGeneral, "", PALLETDOCK_NESTED_KEY(docking, max_localize_attempts), "",
     "first-fit attempts before the docking aborts",
     &Option<&ServerOptions::docking, &DockingSessionOptions::max_localize_attempts>,
     DockingSessionOptions::kMaxLocalizeAttemptsRange},
    {Section::kGeneral, "", PALLETDOCK_NESTED_KEY(docking, relocalize_period), "",
     "time between re-localizations while driving",
     &Option<&ServerOptions::docking, &DockingSessionOptions::relocalize_period>,
     DockingSessionOptions::kRelocalizePeriodRange},
    {Section::kGeneral, "", PALLETDOCK_NESTED_KEY(docking, near_relocalize_period), "",
     "time between re-localizations once at most `docking.near_distance` of path is left",
     &Option<&ServerOptions::docking, &DockingSessionOptions::near_relocalize_period>,
     DockingSessionOptions::kNearRelocalizePeriodRange},
    {Section::kGeneral, "", PALLETDOCK_NESTED_KEY(docking, near_distance), "",
     "path left from which `docking.near_relocalize_period` applies",
     &Option<&ServerOptions::docking, &DockingSessionOptions::near_distance>,
     DockingSessionOptions::kNearDistanceRange},
    {Section::kGeneral, "", PALLETDOCK_NESTED_KEY(docking, fix_gain), "",
     "share of a re-localization in the position estimate",
     &Option<&ServerOptions::docking, &DockingSessionOptions::fusion,
             &OdometryFusionOptions::position_gain>,
     OdometryFusionOptions::kPositionGainRange},
    {Section::kGeneral, "", PALLETDOCK_NESTED_KEY(docking, heading_fix_gain), "",
     "share of a re-localization in the heading estimate",
     &Option<&ServerOptions::docking, &DockingSessionOptions::fusion,
             &OdometryFusionOptions::heading_gain>,
     OdometryFusionOptions::kHeadingGainRange},
    {Section::kGeneral, "", PALLETDOCK_NESTED_KEY(docking, drift_gain), "",
     "share of a re-localization's heading innovation in an estimated odometry heading-drift "
     "rate (an alpha-beta filter); 0 turns it off; below `docking.heading_fix_gain`",
     &Option<&ServerOptions::docking, &DockingSessionOptions::fusion,
             &OdometryFusionOptions::drift_gain>,
     OdometryFusionOptions::kDriftGainRange},
    {Section::kGeneral, "", PALLETDOCK_NESTED_KEY(docking, stopping_lag), "",
     "drive lag for trucks whose start gives no `vehicle.stopping_lag`",
     &Option<&ServerOptions::docking, &DockingSessionOptions::controller,
             &PcSlidingOptions::stopping_lead_time>,
     DockingSessionOptions::kStoppingLagRange},
    {Section::kGeneral, "", PALLETDOCK_NESTED_KEY(docking, standoff), "",
     "final posture's distance before the pallet face",
     &Option<&ServerOptions::docking, &DockingSessionOptions::goal, &DockingGoalOptions::standoff>,
     DockingGoalOptions::kStandoffRange},
    {Section::kGeneral, "", PALLETDOCK_NESTED_KEY(docking, final_approach_length), "",
     "straight final approach",
     &Option<&ServerOptions::docking, &DockingSessionOptions::goal,
             &DockingGoalOptions::final_approach_length>,
     DockingGoalOptions::kFinalApproachLengthRange},
    {Section::kGeneral, "", PALLETDOCK_NESTED_KEY(docking, lookahead), "", "PC-Sliding lookahead",
     &Option<&ServerOptions::docking, &DockingSessionOptions::controller,
             &PcSlidingOptions::lookahead>,
     PcSlidingOptions::kLookaheadRange},
    {Section::kGeneral, "dock-idle-timeout", PALLETDOCK_NESTED_KEY(docking, idle_timeout), "S",
     "time a Dock stream may be silent (nothing read, or a write blocked) before it is "
     "cancelled and its docking aborted",
     &Option<&ServerOptions::dock_streams, &DockStreamOptions::idle_timeout>,
     OptionRange::In(0.1, 3600, "s")},
    {Section::kGeneral, "dock-resume-grace", PALLETDOCK_NESTED_KEY(docking, resume_grace), "S",
     "time a Dock session whose stream broke is kept for the truck to resume it",
     &Option<&ServerOptions::dock_streams, &DockStreamOptions::resume_grace>,
     OptionRange::In(0, 3600, "s")},
    {Section::kGeneral, "print-config-table", kNoKey, "",
     "print this table of flags and config keys in Markdown (docs/operations.md) and exit",
     std::monostate(), OptionRange::Any(), ""},
    {Section::kGeneral, "help", kNoKey, "", "print this text and exit", std::monostate(),
     OptionRange::Any(), ""},
};

#undef PALLETDOCK_KEY
#undef PALLETDOCK_NESTED_KEY
#undef PALLETDOCK_LIST_KEY

// The position of `T` among the alternatives of `Variant`.
template <typename Variant, typename T, size_t I = 0>
constexpr size_t IndexOf() {
  if constexpr (std::is_same_v<std::variant_alternative_t<I, Variant>, T>)
    return I;
  else
    return IndexOf<Variant, T, I + 1>();
}

template <typename T>
constexpr bool Holds(const OptionField& option) {
  return option.index() == IndexOf<OptionField, OptionRef<T>>();
}
template <typename T>
constexpr bool Holds(const ConfigReader& read) {
  return read.index() == IndexOf<ConfigReader, ConfigRead<T>>();
}

// Whether a setting's option can hold its config key's values: checked for
// the whole table at compile time (below), so that no value is ever
// converted between kinds or dropped.
constexpr bool KindsAgree(const Setting& s) {
  const ConfigReader& read = s.key.read;
  if (std::holds_alternative<std::monostate>(read)) return true;  // flag only
  if (std::holds_alternative<std::monostate>(s.option))
    return Holds<std::vector<std::string>>(read);  // a list, read by the parser
  if (Holds<std::string>(s.option)) return Holds<std::string>(read);
  if (Holds<bool>(s.option)) return Holds<bool>(read);
  if (Holds<int>(s.option) || Holds<int64_t>(s.option)) return Holds<int64_t>(read);
  if (Holds<uint64_t>(s.option)) return Holds<uint64_t>(read);
  return Holds<double>(s.option) && Holds<double>(read);
}

// Integer options need a finite range inside their type (an out-of-range
// config integer is an error, not a wrapped value); a seed takes any value.
constexpr bool RangeFitsKind(const Setting& s) {
  if (Holds<int>(s.option))
    return s.range.bounded() && s.range.min >= std::numeric_limits<int>::min() &&
           s.range.max <= std::numeric_limits<int>::max();
  if (Holds<int64_t>(s.option))  // exactly representable as a double
    return s.range.bounded() && s.range.max <= 0x1p53 && s.range.min >= -0x1p53;
  if (Holds<uint64_t>(s.option)) return s.range.unbounded();
  return true;
}

constexpr bool TableIsSound() {
  for (const Setting& s : kSettings) {
    if (!KindsAgree(s) || !RangeFitsKind(s)) return false;
    if (*s.flag == '\0' && *s.key.path == '\0') return false;
  }
  return true;
}
static_assert(TableIsSound(),
              "a setting's option and config key differ in kind, an integer setting has no "
              "finite range, or a setting has neither flag nor key");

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

bool IsNumeric(const Setting& s) {
  return Holds<int>(s.option) || Holds<int64_t>(s.option) || Holds<uint64_t>(s.option) ||
         Holds<double>(s.option);
}

// A reference to the option of `s` in `options`, read only (the option
// functions take ServerOptions&; nothing is written through it).
template <typename Ref>
const auto& ReadOption(Ref ref, const ServerOptions& options) {
  return ref(const_cast<ServerOptions&>(options));
}

// The option's value as a number (numeric settings).
double NumericValue(const Setting& s, const ServerOptions& options) {
  return std::visit(
      [&options](auto ref) -> double {
        if constexpr (std::is_same_v<decltype(ref), std::monostate>) {
          return 0.0;
        } else {
          const auto& value = ReadOption(ref, options);
          using T = std::decay_t<decltype(value)>;
          if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>)
            return static_cast<double>(value);
          else
            return 0.0;
        }
      },
      s.option);
}

template <typename T>
std::string NumberText(T value) {
  if constexpr (std::is_integral_v<T>)
    return std::to_string(value);
  else
    return FormatValue(value);
}

// "limits.max_streams: must be in [1, 100000], not 0".
template <typename T>
Status RangeError(const std::string& name, const Setting& s, T value) {
  return Status::InvalidArgument(name + ": must be " + s.range.Text() + ", not " +
                                 NumberText(value));
}

// The default of `s` as --help shows it.
std::string DefaultText(const Setting& s) {
  if (s.default_text != nullptr) return s.default_text;
  const ServerOptions defaults;
  return std::visit(
      [&defaults](auto ref) -> std::string {
        if constexpr (std::is_same_v<decltype(ref), std::monostate>) {
          return "";
        } else {
          const auto& value = ReadOption(ref, defaults);
          using T = std::decay_t<decltype(value)>;
          if constexpr (std::is_same_v<T, std::string>)
            return value;
          else if constexpr (std::is_same_v<T, bool>)
            return value ? "true" : "false";
          else
            return cli::FormatNumber(static_cast<double>(value));
        }
      },
      s.option);
}

// Markdown as plain text: `code` without its backticks, [text](target) as text.
std::string PlainText(const std::string& markdown) {
  std::string out;
  for (size_t i = 0; i < markdown.size(); ++i) {
    const char c = markdown[i];
    if (c == '`') continue;
    if (c == '[') {
      const size_t close = markdown.find("](", i);
      const size_t end = close == std::string::npos ? close : markdown.find(')', close);
      if (end != std::string::npos) {
        out += markdown.substr(i + 1, close - i - 1);
        i = end;
        continue;
      }
    }
    out += c;
  }
  return out;
}

// The help of `s` as --help shows it, its range, unit and default in one
// note: "threads doing localizations and plans (in [0, 256]; default 0: one
// per core)".
std::string HelpText(const Setting& s) {
  std::vector<std::string> notes;
  if (IsNumeric(s) && !s.range.unbounded())
    notes.push_back(s.range.Text());
  else if (IsNumeric(s) && *s.range.unit != '\0')
    notes.push_back(s.range.unit);
  if (const std::string d = DefaultText(s); !d.empty()) {
    const std::string note = cli::DefaultNote(d);  // " (default 10)"
    notes.push_back(note.substr(2, note.size() - 3));
  }
  std::string help = PlainText(s.help);
  for (size_t i = 0; i < notes.size(); ++i) help += (i == 0 ? " (" : "; ") + notes[i];
  return notes.empty() ? help : help + ")";
}

cli::Flag FlagOf(const Setting& s) { return {s.flag, s.value_name, HelpText(s)}; }

const Setting* SettingOfFlag(const std::string& flag) {
  for (const Setting& s : kSettings) {
    if (flag == s.flag) return &s;
  }
  return nullptr;
}

// The JSON names protobuf's parser takes for a field: its own and its
// lowerCamelCase json_name ("max_streams", "maxStreams").
bool JsonNameMatches(const std::string& json_name, const std::string& field) {
  if (json_name == field) return true;
  std::string camel;
  for (size_t i = 0; i < field.size(); ++i) {
    if (field[i] == '_' && i + 1 < field.size()) {
      camel += static_cast<char>(std::toupper(static_cast<unsigned char>(field[++i])));
    } else {
      camel += field[i];
    }
  }
  return json_name == camel;
}

// The JSON value at the dotted `path` of `root`, nullptr when absent or null.
const google::protobuf::Value* JsonValueAt(const google::protobuf::Struct& root,
                                           const std::string& path) {
  const google::protobuf::Struct* object = &root;
  size_t start = 0;
  for (;;) {
    const size_t dot = path.find('.', start);
    const std::string name = path.substr(start, dot == std::string::npos ? dot : dot - start);
    const google::protobuf::Value* found = nullptr;
    for (const auto& [json_name, value] : object->fields()) {
      if (JsonNameMatches(json_name, name)) found = &value;
    }
    if (found == nullptr || found->has_null_value()) return nullptr;
    if (dot == std::string::npos) return found;
    if (!found->has_struct_value()) return nullptr;  // protobuf's parser reported it
    object = &found->struct_value();
    start = dot + 1;
  }
}

std::string MarkdownDefault(const Setting& s) {
  const std::string text = DefaultText(s);
  if (text.empty() || s.default_text != nullptr) return text;
  if (Holds<std::string>(s.option)) return "`" + text + "`";
  if (std::string(s.range.unit) == "bytes") {
    const double bytes = NumericValue(s, ServerOptions());
    const double mib = bytes / (1 << 20);
    if (bytes >= (1 << 20) && mib == std::floor(mib))
      return text + " (" + cli::FormatNumber(mib) + " MiB)";
  }
  return text;
}

// A Markdown table cell: no line breaks, '|' escaped.
std::string Cell(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '|')
      out += "\\|";
    else
      out += c == '\n' ? ' ' : c;
  }
  return out;
}

}  // namespace

std::vector<cli::Flag> ServerFlags() {
  std::vector<cli::Flag> flags;
  for (const Setting& s : kSettings) {
    if (*s.flag != '\0') flags.push_back(FlagOf(s));
  }
  return flags;
}

Status ApplyServerFlag(const cli::CommandLine& flags, const std::string& flag,
                       ServerOptions* options) {
  const Setting* setting = SettingOfFlag(flag);
  if (setting == nullptr) return Status::Ok();
  const std::string text = flags.Value(flag).value_or("");
  // "rate_limits.requests_per_second (--rate-limit-requests)", as the
  // config file's key and the flag are one setting.
  const std::string name = *setting->key.path != '\0'
                               ? std::string(setting->key.path) + " (--" + flag + ")"
                               : "--" + flag;
  return std::visit(
      [&](auto ref) -> Status {
        if constexpr (std::is_same_v<decltype(ref), std::monostate>) {
          return Status::Ok();  // the parser's own (--config, --model-file, --help)
        } else {
          auto& target = ref(*options);
          using T = std::decay_t<decltype(target)>;
          if constexpr (std::is_same_v<T, std::string>) {
            target = text;
          } else if constexpr (std::is_same_v<T, bool>) {
            if (*setting->value_name == '\0') {
              target = true;  // a switch
            } else if (text == "true" || text == "false") {
              target = text == "true";  // --fleet-page=false
            } else {
              return Status::InvalidArgument(name + ": '" + text + "' is not true or false");
            }
          } else if constexpr (std::is_same_v<T, double>) {
            const StatusOr<double> v = flags.Double(flag, target);
            if (!v.ok()) return v.status();
            if (!setting->range.Contains(*v)) return RangeError(name, *setting, *v);
            target = *v;
          } else {
            const StatusOr<long long> v = flags.Integer(flag, 0);
            if (!v.ok()) return v.status();
            if (!setting->range.Contains(static_cast<double>(*v)) ||
                (std::is_unsigned_v<T> && *v < 0))
              return RangeError(name, *setting, *v);
            target = static_cast<T>(*v);
          }
          return Status::Ok();
        }
      },
      setting->option);
}

Status CheckConfigJsonTypes(const std::string& json) {
  google::protobuf::Struct root;
  // The text parsed as ServerConfig already; what does not parse as a
  // Struct is left to that parser's message.
  if (!JsonToMessage(json, &root).ok()) return Status::Ok();
  for (const Setting& s : kSettings) {
    const bool is_bool = Holds<bool>(s.key.read);
    const bool is_list = Holds<std::vector<std::string>>(s.key.read);
    if (!is_bool && !is_list) continue;  // protobuf checks strings and numbers well
    const google::protobuf::Value* value = JsonValueAt(root, s.key.path);
    if (value == nullptr) continue;
    if (is_bool && !value->has_bool_value())
      return Status::InvalidArgument(std::string(s.key.path) +
                                     ": must be true or false, without quotes");
    if (is_list && !value->has_list_value())
      return Status::InvalidArgument(std::string(s.key.path) +
                                     ": must be a list of file names, [\"site.json\"]");
  }
  return Status::Ok();
}

Status ApplyServerConfig(const v1::ServerConfig& config, ServerOptions* options) {
  for (const Setting& s : kSettings) {
    PALLETDOCK_RETURN_IF_ERROR(std::visit(
        [&](auto ref, auto read) -> Status {
          using Ref = decltype(ref);
          using Reader = decltype(read);
          if constexpr (std::is_same_v<Ref, std::monostate> ||
                        std::is_same_v<Reader, std::monostate>) {
            return Status::Ok();  // flag only, or a list the parser reads
          } else {
            using T = std::decay_t<decltype(ref(*options))>;
            using Value =
                typename std::invoke_result_t<Reader, const v1::ServerConfig&>::value_type;
            // Only the pairs KindsAgree allows exist in the table.
            if constexpr (std::is_same_v<T, std::string> != std::is_same_v<Value, std::string> ||
                          std::is_same_v<T, bool> != std::is_same_v<Value, bool> ||
                          std::is_same_v<Value, std::vector<std::string>>) {
              return Status::Ok();
            } else {
              const std::optional<Value> value = read(config);
              if (!value) return Status::Ok();
              if constexpr (std::is_arithmetic_v<Value> && !std::is_same_v<Value, bool>) {
                if (!s.range.Contains(static_cast<double>(*value)))
                  return RangeError(s.key.path, s, *value);
              }
              ref(*options) = static_cast<T>(*value);
              return Status::Ok();
            }
          }
        },
        s.option, s.key.read));
  }
  return Status::Ok();
}

bool CheckServerRanges(const ServerOptions& options, std::string* error) {
  for (const Setting& s : kSettings) {
    if (!IsNumeric(s)) continue;
    const double value = NumericValue(s, options);
    if (s.range.Contains(value)) continue;
    const std::string name = *s.key.path != '\0' ? s.key.path : std::string("--") + s.flag;
    if (error) *error = RangeError(name, s, value).message();
    return false;
  }
  return true;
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
    if (*s.key.path == '\0') continue;
    std::string line = std::string("  ") + s.key.path;
    line += std::string(std::max<int>(2, kColumn - static_cast<int>(line.size())), ' ');
    const std::string help = *s.flag != '\0' ? std::string("as --") + s.flag : HelpText(s);
    usage += line + cli::Wrap(help, static_cast<int>(line.size()), kColumn, 92) + "\n";
  }
  return usage + kExample;
}

std::string ServerConfigTable() {
  std::string table =
      "| config key | flag | default | range | meaning |\n"
      "| --- | --- | --- | --- | --- |\n";
  for (const Setting& s : kSettings) {
    const std::string key = *s.key.path != '\0' ? "`" + std::string(s.key.path) + "`" : "";
    std::string flag;
    if (*s.flag != '\0') {
      flag = "`--" + std::string(s.flag) + (*s.value_name != '\0' ? " " : "") + s.value_name + "`";
    }
    std::string range;
    if (IsNumeric(s) && !s.range.unbounded()) {
      range = s.range.Text();
      if (range.rfind("in ", 0) == 0) range.erase(0, 3);
    } else if (IsNumeric(s) && *s.range.unit != '\0') {
      range = s.range.unit;
    }
    std::string row = "|";
    for (const std::string& cell : {key, flag, Cell(MarkdownDefault(s)), Cell(range), Cell(s.help)})
      row += cell.empty() ? " |" : " " + cell + " |";
    table += row + "\n";
  }
  return table;
}

std::vector<std::string> ServerConfigKeys() {
  std::vector<std::string> keys;
  for (const Setting& s : kSettings) {
    if (*s.key.path != '\0') keys.push_back(s.key.path);
  }
  return keys;
}

}  // namespace palletdock::server
