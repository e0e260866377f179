#include "server/server_options.h"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <thread>

#include "palletdock/v1/server_config.pb.h"
#include "server/adapters/colour_model_adapter.h"
#include "server/adapters/json_io.h"

namespace palletdock::server {
namespace {

bool Fail(std::string* error, const std::string& message) {
  if (error != nullptr) *error = message;
  return false;
}

bool Positive(double v) { return std::isfinite(v) && v > 0.0; }

constexpr char kUsage[] =
    "usage: palletdockd [--listen HOST:PORT] [--metrics HOST:PORT] [--config FILE]\n"
    "                   [--workers N] [--queue-capacity N] [--drain-seconds S]\n"
    "                   [--tls-cert FILE --tls-key FILE [--tls-client-ca FILE]]\n"
    "                   [--allow-insecure-plaintext] [rate limit and connection flags]\n"
    "\n"
    "The palletdock gRPC server (service palletdock.v1.Palletdock, standard\n"
    "grpc.health.v1 health checking and server reflection). Runs with no\n"
    "configuration: built-in pallet models and the defaults below.\n"
    "\n"
    "  --listen HOST:PORT     gRPC address (default 127.0.0.1:50051; port 0 picks a\n"
    "                         free port; the address is printed as 'listening on ...')\n"
    "  --metrics HOST:PORT    Prometheus text format on http://HOST:PORT/metrics\n"
    "                         (default 127.0.0.1:9464; '' disables)\n"
    "  --fleet-page BOOL      the live fleet page on the metrics listener: http://HOST:PORT/\n"
    "                         and its JSON, /fleet.json (default true; false turns both off)\n"
    "  --config FILE          JSON config file, keys below; flags override it\n"
    "  --workers N            threads doing localizations and plans (default: one per core)\n"
    "  --queue-capacity N     requests that may wait for a worker; beyond that new\n"
    "                         requests get RESOURCE_EXHAUSTED at once (default 4 per worker)\n"
    "  --drain-seconds S      on SIGTERM or SIGINT, time given to in-flight calls and\n"
    "                         streams before the server exits (default 10)\n"
    "  --dock-idle-timeout S  a Dock stream silent this long (nothing read, or a write\n"
    "                         blocked) is cancelled and its docking aborted (default 10)\n"
    "  --dock-resume-grace S  a Dock session whose stream broke is kept this long for\n"
    "                         the truck to resume it (default 15)\n"
    "  --help                 this text\n"
    "\n"
    "Security:\n"
    "  --tls-cert FILE        server certificate chain (PEM): serve gRPC over TLS\n"
    "  --tls-key FILE         the certificate's private key (PEM)\n"
    "  --tls-client-ca FILE   CA certificates (PEM): mutual TLS, every client must present\n"
    "                         a certificate this CA signed. A certificate whose subject CN\n"
    "                         is 'truck:ID' is truck ID: its Dock streams and unary calls\n"
    "                         act for ID only (another start.truck_id gets\n"
    "                         PERMISSION_DENIED). Any other CN (a WMS) may make unary\n"
    "                         calls but may not open Dock streams.\n"
    "  --allow-insecure-plaintext  serve plaintext gRPC on a non-loopback address; without\n"
    "                         it palletdockd refuses to start plaintext off loopback\n"
    "\n"
    "Per-truck rate limits (token buckets; a rate of 0 disables one). Beyond them the\n"
    "call, or the Dock stream, ends with RESOURCE_EXHAUSTED naming the truck and the limit:\n"
    "  --rate-limit-requests R        unary calls per second of a truck certificate, and\n"
    "                                 Dock stream opens per second of a truck (20)\n"
    "  --rate-limit-requests-burst B  calls at once after an idle time (40)\n"
    "  --rate-limit-stream-messages R messages per second in one truck's Dock stream\n"
    "                                 (1000: 13 x a truck's 25 Hz scans + 50 Hz odometry)\n"
    "  --rate-limit-stream-burst B    stream messages at once (2000: an unpaced simulated\n"
    "                                 docking; replay long logs slower or raise it)\n"
    "\n"
    "Connections (HTTP/2; seconds):\n"
    "  --max-connection-age S        connections older than this are asked to go away, so\n"
    "                                clients reconnect and rebalance onto new pods behind a\n"
    "                                headless Service (600; 0 = never)\n"
    "  --max-connection-age-grace S  calls and Dock streams on such a connection get this\n"
    "                                long to finish (120)\n"
    "  --keepalive-time S            ping an idle connection this often (60)\n"
    "  --keepalive-timeout S         close it when a ping gets no answer this long (20)\n"
    "\n"
    "Config file keys (palletdock.v1.ServerConfig in protobuf's JSON mapping; every\n"
    "key optional, unknown keys are an error):\n"
    "  listen, metrics, workers, queue_capacity, drain_seconds   as the flags\n"
    "  fleet_page                      as --fleet-page (true)\n"
    "  tls.cert_file, tls.key_file, tls.client_ca_file           as --tls-cert, --tls-key,\n"
    "                                                            --tls-client-ca\n"
    "  allow_insecure_plaintext        as the flag (false)\n"
    "  rate_limits.requests_per_second          (20)\n"
    "  rate_limits.requests_burst               (40)\n"
    "  rate_limits.stream_messages_per_second   (1000)\n"
    "  rate_limits.stream_messages_burst        (2000)\n"
    "  connections.max_connection_age           (600)\n"
    "  connections.max_connection_age_grace     (120)\n"
    "  connections.keepalive_time               (60)\n"
    "  connections.keepalive_timeout            (20)\n"
    "  limits.max_message_bytes        largest request message (16777216)\n"
    "  limits.max_scans_per_request    scans in one Localize call (100)\n"
    "  limits.max_beams_per_scan       beams in one scan (10000)\n"
    "  limits.max_monte_carlo_samples  monte_carlo_samples of a call (1000)\n"
    "  limits.max_streams              simultaneous Dock streams (200)\n"
    "  limits.max_image_bytes          image data in one Localize call (8388608)\n"
    "  limits.max_image_pixels         decoded image width x height (16777216)\n"
    "  limits.max_model_blocks         blocks of a model_definition (64)\n"
    "  limits.max_model_extent         m, depth and width of a model_definition (3)\n"
    "  limits.max_distance_field_bytes distance field one model may need (8388608)\n"
    "  limits.distance_field_cache_bytes  distance fields kept for reuse, least\n"
    "                                  recently used dropped beyond it (67108864)\n"
    "  limits.max_stream_image_bytes   encoded bytes of one Dock stream image (1048576)\n"
    "  limits.max_session_image_bytes  decoded images one Dock session keeps (33554432)\n"
    "  limits.max_image_memory_bytes   decoded Dock images of all streams; an image\n"
    "                                  beyond it is dropped and counted (268435456)\n"
    "  limits.max_model_name_length    characters of a model name (128)\n"
    "  localizer.seed                  seed when a call gives none (1)\n"
    "  localizer.range_sigma           scanner range sigma, m, when a call gives none (0.01)\n"
    "  localizer.max_detection_range   detection range without a prior, m (5)\n"
    "  localizer.max_attempts          genetic-search rounds before giving up (3)\n"
    "  planner.max_curvature           1/m, PlanPath and Dock plans (3)\n"
    "  planner.max_curvature_rate      1/m^2 (10)\n"
    "  docking.initial_scans           scans averaged for a stream's first fit (5)\n"
    "  docking.max_localize_attempts   first-fit attempts before aborting (3)\n"
    "  docking.relocalize_period       s between re-localizations while driving (0.5)\n"
    "  docking.fix_gain                share of a re-localization in the position (0.3)\n"
    "  docking.heading_fix_gain        share of a re-localization in the heading (0.15)\n"
    "  docking.near_relocalize_period  s between re-localizations once at most\n"
    "                                  docking.near_distance m of path are left (0.1, 1.5)\n"
    "  docking.drift_gain              share of a re-localization in the odometry's\n"
    "                                  heading drift rate (0: off)\n"
    "  docking.stopping_lag            s the drive lags a stop, when the truck's\n"
    "                                  start.vehicle.stopping_lag is unset (0.1)\n"
    "  docking.standoff                final posture's distance before the pallet face, m (0.3)\n"
    "  docking.final_approach_length   straight final approach, m (0.8)\n"
    "  docking.lookahead               PC-Sliding lookahead, m (0.45)\n"
    "  docking.idle_timeout            s a Dock stream may be silent (nothing read, or a\n"
    "                                  write blocked) before it is cancelled and its\n"
    "                                  docking aborted (10); flag --dock-idle-timeout\n"
    "  docking.resume_grace            s a session whose stream broke is kept for the\n"
    "                                  truck to resume it (15); flag --dock-resume-grace\n"
    "  vision.colour_model_file        colour model JSON for calls that send images but no\n"
    "                                  colour_model (the shipped default model)\n"
    "\n"
    "Example: {\"listen\": \"0.0.0.0:50051\", \"workers\": 2, \"limits\": {\"max_streams\": 60},\n"
    "          \"tls\": {\"cert_file\": \"server.pem\", \"key_file\": \"server.key\",\n"
    "                  \"client_ca_file\": \"fleet-ca.pem\"}}\n";

// Copies the set fields of the config into the options.
void ApplyConfig(const v1::ServerConfig& c, ServerOptions* o) {
  if (c.has_listen()) o->listen = c.listen();
  if (c.has_metrics()) o->metrics = c.metrics();
  if (c.has_fleet_page()) o->fleet_page = c.fleet_page();
  if (c.has_workers()) o->workers = c.workers();
  if (c.has_queue_capacity()) o->queue_capacity = c.queue_capacity();
  if (c.has_drain_seconds()) o->drain_seconds = c.drain_seconds();
  if (c.tls().has_cert_file()) o->tls.cert_file = c.tls().cert_file();
  if (c.tls().has_key_file()) o->tls.key_file = c.tls().key_file();
  if (c.tls().has_client_ca_file()) o->tls.client_ca_file = c.tls().client_ca_file();
  if (c.has_allow_insecure_plaintext()) o->allow_insecure_plaintext = c.allow_insecure_plaintext();
  const v1::RateLimitConfig& r = c.rate_limits();
  if (r.has_requests_per_second()) o->rate_limits.requests.per_second = r.requests_per_second();
  if (r.has_requests_burst()) o->rate_limits.requests.burst = r.requests_burst();
  if (r.has_stream_messages_per_second())
    o->rate_limits.stream_messages.per_second = r.stream_messages_per_second();
  if (r.has_stream_messages_burst())
    o->rate_limits.stream_messages.burst = r.stream_messages_burst();
  const v1::ConnectionConfig& n = c.connections();
  if (n.has_max_connection_age()) o->connections.max_connection_age = n.max_connection_age();
  if (n.has_max_connection_age_grace())
    o->connections.max_connection_age_grace = n.max_connection_age_grace();
  if (n.has_keepalive_time()) o->connections.keepalive_time = n.keepalive_time();
  if (n.has_keepalive_timeout()) o->connections.keepalive_timeout = n.keepalive_timeout();
  const v1::Limits& l = c.limits();
  if (l.has_max_message_bytes()) o->limits.max_message_bytes = l.max_message_bytes();
  if (l.has_max_scans_per_request()) o->limits.max_scans_per_request = l.max_scans_per_request();
  if (l.has_max_beams_per_scan()) o->limits.max_beams_per_scan = l.max_beams_per_scan();
  if (l.has_max_monte_carlo_samples())
    o->limits.max_monte_carlo_samples = l.max_monte_carlo_samples();
  if (l.has_max_streams()) o->limits.max_streams = l.max_streams();
  if (l.has_max_image_bytes()) o->limits.max_image_bytes = l.max_image_bytes();
  if (l.has_max_image_pixels()) o->limits.max_image_pixels = l.max_image_pixels();
  if (l.has_max_model_blocks()) o->limits.max_model_blocks = l.max_model_blocks();
  if (l.has_max_model_extent()) o->limits.max_model_extent = l.max_model_extent();
  if (l.has_max_distance_field_bytes())
    o->limits.max_distance_field_bytes = l.max_distance_field_bytes();
  if (l.has_distance_field_cache_bytes())
    o->limits.distance_field_cache_bytes = l.distance_field_cache_bytes();
  if (l.has_max_stream_image_bytes()) o->limits.max_stream_image_bytes = l.max_stream_image_bytes();
  if (l.has_max_session_image_bytes())
    o->limits.max_session_image_bytes = l.max_session_image_bytes();
  if (l.has_max_image_memory_bytes()) o->limits.max_image_memory_bytes = l.max_image_memory_bytes();
  if (l.has_max_model_name_length()) o->limits.max_model_name_length = l.max_model_name_length();
  if (c.vision().has_colour_model_file()) o->colour_model_file = c.vision().colour_model_file();
  const v1::LocalizerConfig& z = c.localizer();
  if (z.has_seed()) o->localizer.seed = z.seed();
  if (z.has_range_sigma()) o->localizer.range_sigma = z.range_sigma();
  if (z.has_max_detection_range()) o->localizer.max_detection_range = z.max_detection_range();
  if (z.has_max_attempts()) o->localizer.max_attempts = z.max_attempts();
  const v1::PlannerConfig& p = c.planner();
  if (p.has_max_curvature()) o->planner.limits.max_curvature = p.max_curvature();
  if (p.has_max_curvature_rate()) o->planner.limits.max_curvature_rate = p.max_curvature_rate();
  o->docking.planner = o->planner;
  const v1::DockingConfig& d = c.docking();
  if (d.has_initial_scans()) o->docking.initial_scans = d.initial_scans();
  if (d.has_max_localize_attempts()) o->docking.max_localize_attempts = d.max_localize_attempts();
  if (d.has_relocalize_period()) o->docking.relocalize_period = d.relocalize_period();
  if (d.has_fix_gain()) o->docking.fix_gain = d.fix_gain();
  if (d.has_heading_fix_gain()) o->docking.heading_fix_gain = d.heading_fix_gain();
  if (d.has_near_relocalize_period())
    o->docking.near_relocalize_period = d.near_relocalize_period();
  if (d.has_near_distance()) o->docking.near_distance = d.near_distance();
  if (d.has_drift_gain()) o->docking.drift_gain = d.drift_gain();
  if (d.has_stopping_lag()) o->docking.controller.stopping_lead_time = d.stopping_lag();
  if (d.has_standoff()) o->docking.goal.standoff = d.standoff();
  if (d.has_final_approach_length()) {
    o->docking.goal.final_approach_length = d.final_approach_length();
    o->docking.controller.final_approach_distance = d.final_approach_length();
  }
  if (d.has_lookahead()) o->docking.controller.lookahead = d.lookahead();
  if (d.has_idle_timeout()) o->docking.idle_timeout = d.idle_timeout();
  if (d.has_resume_grace()) o->docking.resume_grace = d.resume_grace();
}

StatusOr<int> ParseInt(const std::string& flag, const std::string& text) {
  char* end = nullptr;
  const long value = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || value < -1000000000L || value > 1000000000L)
    return Status::InvalidArgument("--" + flag + ": not an integer: '" + text + "'");
  return static_cast<int>(value);
}

StatusOr<double> ParseDouble(const std::string& flag, const std::string& text) {
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(value))
    return Status::InvalidArgument("--" + flag + ": not a number: '" + text + "'");
  return value;
}

}  // namespace

bool DockingSessionOptions::IsValid(std::string* error) const {
  if (initial_scans < 1 || initial_scans > 100)
    return Fail(error, "docking.initial_scans: must be in [1, 100]");
  if (max_localize_attempts < 1) return Fail(error, "docking.max_localize_attempts: must be >= 1");
  if (!(std::isfinite(relocalize_period) && relocalize_period >= 0.0))
    return Fail(error, "docking.relocalize_period: must be >= 0 seconds");
  if (!(std::isfinite(near_relocalize_period) && near_relocalize_period >= 0.0))
    return Fail(error, "docking.near_relocalize_period: must be >= 0 seconds");
  if (!(std::isfinite(near_distance) && near_distance >= 0.0))
    return Fail(error, "docking.near_distance: must be >= 0 m");
  if (!(std::isfinite(controller.stopping_lead_time) && controller.stopping_lead_time >= 0.0 &&
        controller.stopping_lead_time <= 2.0))
    return Fail(error, "docking.stopping_lag: must be in [0, 2] seconds");
  if (!(fix_gain > 0.0 && fix_gain <= 1.0))
    return Fail(error, "docking.fix_gain: must be in (0, 1]");
  if (!(heading_fix_gain > 0.0 && heading_fix_gain <= 1.0))
    return Fail(error, "docking.heading_fix_gain: must be in (0, 1]");
  if (!(drift_gain >= 0.0 && drift_gain < heading_fix_gain))
    return Fail(error, "docking.drift_gain: must be in [0, docking.heading_fix_gain)");
  if (!Positive(max_fix_position_jump))
    return Fail(error, "docking.max_fix_position_jump: must be positive");
  if (!(std::isfinite(resume_grace) && resume_grace >= 0.0 && resume_grace <= 3600.0))
    return Fail(error, "docking.resume_grace: must be in [0, 3600] seconds");
  if (!(std::isfinite(idle_timeout) && idle_timeout >= 0.1 && idle_timeout <= 3600.0))
    return Fail(error, "docking.idle_timeout: must be in [0.1, 3600] seconds");
  if (!Positive(max_fix_heading_jump))
    return Fail(error, "docking.max_fix_heading_jump: must be positive");
  std::string sub;
  if (!goal.IsValid(&sub)) return Fail(error, "docking.goal: " + sub);
  if (!planner.IsValid(&sub)) return Fail(error, "planner: " + sub);
  if (!controller.IsValid(&sub)) return Fail(error, "docking." + sub);
  return true;
}

bool RequestLimits::IsValid(std::string* error) const {
  if (max_message_bytes < 1024) return Fail(error, "limits.max_message_bytes: must be >= 1024");
  if (max_scans_per_request < 1) return Fail(error, "limits.max_scans_per_request: must be >= 1");
  if (max_beams_per_scan < 2) return Fail(error, "limits.max_beams_per_scan: must be >= 2");
  if (max_monte_carlo_samples < 2)
    return Fail(error, "limits.max_monte_carlo_samples: must be >= 2");
  if (max_streams < 1) return Fail(error, "limits.max_streams: must be >= 1");
  if (max_image_bytes < 1) return Fail(error, "limits.max_image_bytes: must be >= 1");
  if (max_image_pixels < 1) return Fail(error, "limits.max_image_pixels: must be >= 1");
  if (max_model_blocks < 1 || max_model_blocks > 10000)
    return Fail(error, "limits.max_model_blocks: must be in [1, 10000]");
  if (!(std::isfinite(max_model_extent) && max_model_extent > 0.0 && max_model_extent <= 20.0))
    return Fail(error, "limits.max_model_extent: must be in (0, 20] m");
  if (max_distance_field_bytes < (64 << 10))
    return Fail(error, "limits.max_distance_field_bytes: must be >= 65536");
  if (distance_field_cache_bytes < 0)
    return Fail(error, "limits.distance_field_cache_bytes: must be >= 0 (0 keeps none)");
  if (max_stream_image_bytes < 1) return Fail(error, "limits.max_stream_image_bytes: must be >= 1");
  if (max_session_image_bytes < 1)
    return Fail(error, "limits.max_session_image_bytes: must be >= 1");
  if (max_image_memory_bytes < max_session_image_bytes)
    return Fail(error, "limits.max_image_memory_bytes: must be >= limits.max_session_image_bytes");
  if (max_model_name_length < 8 || max_model_name_length > 4096)
    return Fail(error, "limits.max_model_name_length: must be in [8, 4096]");
  return true;
}

bool CheckListenAddress(const std::string& address, const std::string& field, bool allow_unix,
                        std::string* error) {
  const std::string what = field + ": '" + address + "'";
  if (address.empty()) return Fail(error, field + ": empty; give HOST:PORT");
  if (allow_unix && (address.rfind("unix:", 0) == 0 || address.rfind("unix-abstract:", 0) == 0))
    return address.find(':') + 1 < address.size() || Fail(error, what + " names no socket path");
  std::string host, port;
  if (address[0] == '[') {
    const size_t close = address.find(']');
    if (close == std::string::npos) return Fail(error, what + " has '[' but no ']'");
    host = address.substr(0, close + 1);
    if (close + 1 >= address.size() || address[close + 1] != ':')
      return Fail(error, what + " has no port; give [V6]:PORT (port 0 picks a free one)");
    port = address.substr(close + 2);
  } else {
    const size_t colon = address.rfind(':');
    if (colon == std::string::npos)
      return Fail(error, what + " has no port; give HOST:PORT (port 0 picks a free one)");
    host = address.substr(0, colon);
    port = address.substr(colon + 1);
    if (host.find(':') != std::string::npos)
      return Fail(error, what + ": write an IPv6 host in brackets, [V6]:PORT");
  }
  if (host.empty() || host == "[]")
    return Fail(error, what + " has no host; give HOST:PORT (0.0.0.0:PORT for every interface)");
  for (char c : host) {
    if (std::isspace(static_cast<unsigned char>(c)) || !std::isprint(static_cast<unsigned char>(c)))
      return Fail(error, field + ": the host holds spaces or control characters");
  }
  if (port.empty() || port.size() > 5 ||
      port.find_first_not_of("0123456789") != std::string::npos || std::stoi(port) > 65535)
    return Fail(error, what + ": the port must be a number in [0, 65535]");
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
  if (workers < 0 || workers > 256) return Fail(error, "workers: must be in [0, 256]");
  if (queue_capacity < -1 || queue_capacity > 100000)
    return Fail(error, "queue_capacity: must be in [0, 100000]");
  if (!(std::isfinite(drain_seconds) && drain_seconds >= 0.0))
    return Fail(error, "drain_seconds: must be >= 0");
  if (tls.enabled() != !tls.key_file.empty())
    return Fail(error, tls.enabled()
                           ? "tls.key_file (--tls-key): missing; tls.cert_file needs it"
                           : "tls.cert_file (--tls-cert): missing; tls.key_file needs it");
  if (tls.mutual() && !tls.enabled())
    return Fail(error,
                "tls.client_ca_file (--tls-client-ca): mutual TLS needs tls.cert_file and "
                "tls.key_file (--tls-cert, --tls-key) too");
  if (!tls.enabled() && !allow_insecure_plaintext && !IsLoopbackAddress(listen))
    return Fail(error, "listen: " + listen +
                           " is not a loopback address and TLS is off: give tls.cert_file and "
                           "tls.key_file (--tls-cert, --tls-key), or allow_insecure_plaintext "
                           "(--allow-insecure-plaintext) on a network you trust");
  for (const auto& [name, limit] :
       {std::pair<const char*, RateLimit>{"requests", rate_limits.requests},
        {"stream_messages", rate_limits.stream_messages}}) {
    if (!(std::isfinite(limit.per_second) && limit.per_second >= 0.0))
      return Fail(error, std::string("rate_limits.") + name + "_per_second: must be >= 0");
    if (limit.enabled() && !(std::isfinite(limit.burst) && limit.burst >= 1.0))
      return Fail(error, std::string("rate_limits.") + name + "_burst: must be >= 1");
  }
  for (const auto& [name, seconds] :
       {std::pair<const char*, double>{"max_connection_age", connections.max_connection_age},
        {"max_connection_age_grace", connections.max_connection_age_grace},
        {"keepalive_time", connections.keepalive_time},
        {"keepalive_timeout", connections.keepalive_timeout}}) {
    // gRPC takes milliseconds in an int.
    if (!(std::isfinite(seconds) && seconds >= 0.0 && seconds <= 2e6))
      return Fail(error, std::string("connections.") + name + ": must be in [0, 2000000] s");
  }
  if (connections.keepalive_time < 1.0 || connections.keepalive_timeout < 1.0)
    return Fail(error, "connections.keepalive_time, keepalive_timeout: must be >= 1 s");
  std::string sub;
  if (!limits.IsValid(error)) return false;
  if (!localizer.IsValid(&sub)) return Fail(error, "localizer." + sub);
  if (!planner.IsValid(&sub)) return Fail(error, "planner." + sub);
  return docking.IsValid(error);
}

StatusOr<ServerCommandLine> ParseServerCommandLine(const std::vector<std::string>& args) {
  ServerCommandLine result;
  std::vector<std::pair<std::string, std::string>> flags;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (arg == "--help" || arg == "-h") {
      result.help = true;
      return result;
    }
    if (arg.rfind("--", 0) != 0)
      return Status::InvalidArgument("unexpected argument '" + arg + "'");
    std::string name = arg.substr(2), value;
    if (name == "allow-insecure-plaintext") {
      flags.emplace_back(name, "true");
      continue;
    }
    if (const size_t eq = name.find('='); eq != std::string::npos) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
    } else if (i + 1 < args.size()) {
      value = args[++i];
    } else {
      return Status::InvalidArgument("--" + name + ": needs a value");
    }
    static const char* const kFlags[] = {"listen",
                                         "metrics",
                                         "fleet-page",
                                         "config",
                                         "workers",
                                         "queue-capacity",
                                         "drain-seconds",
                                         "tls-cert",
                                         "tls-key",
                                         "tls-client-ca",
                                         "rate-limit-requests",
                                         "rate-limit-requests-burst",
                                         "rate-limit-stream-messages",
                                         "rate-limit-stream-burst",
                                         "max-connection-age",
                                         "max-connection-age-grace",
                                         "keepalive-time",
                                         "keepalive-timeout",
                                         "dock-idle-timeout",
                                         "dock-resume-grace"};
    bool known = false;
    for (const char* f : kFlags) known = known || name == f;
    if (!known) return Status::InvalidArgument("unknown flag --" + name + " (see --help)");
    flags.emplace_back(name, value);
  }
  ServerOptions& options = result.options;
  options.docking.planner = options.planner;
  for (const auto& [name, value] : flags) {
    if (name != "config") continue;
    v1::ServerConfig config;
    if (Status s = ReadJsonFile(value, &config); !s.ok()) return s;
    ApplyConfig(config, &options);
    if (config.vision().has_colour_model_file()) {
      StatusOr<ColourModel> colour = ReadColourModelFile(options.colour_model_file);
      if (!colour.ok())
        return colour.status().WithContext("vision.colour_model_file").WithContext(value);
      options.colour_model = std::move(colour).value();
    }
  }
  for (const auto& [name, value] : flags) {
    if (name == "listen") options.listen = value;
    if (name == "metrics") options.metrics = value;
    if (name == "fleet-page") {
      if (value != "true" && value != "false")
        return Status::InvalidArgument("--fleet-page: '" + value + "' is not true or false");
      options.fleet_page = value == "true";
    }
    if (name == "workers") {
      StatusOr<int> v = ParseInt(name, value);
      if (!v.ok()) return v.status();
      options.workers = *v;
    }
    if (name == "queue-capacity") {
      StatusOr<int> v = ParseInt(name, value);
      if (!v.ok()) return v.status();
      options.queue_capacity = *v;
    }
    if (name == "tls-cert") options.tls.cert_file = value;
    if (name == "tls-key") options.tls.key_file = value;
    if (name == "tls-client-ca") options.tls.client_ca_file = value;
    if (name == "allow-insecure-plaintext") options.allow_insecure_plaintext = true;
    const std::pair<const char*, double*> seconds_flags[] = {
        {"drain-seconds", &options.drain_seconds},
        {"rate-limit-requests", &options.rate_limits.requests.per_second},
        {"rate-limit-requests-burst", &options.rate_limits.requests.burst},
        {"rate-limit-stream-messages", &options.rate_limits.stream_messages.per_second},
        {"rate-limit-stream-burst", &options.rate_limits.stream_messages.burst},
        {"max-connection-age", &options.connections.max_connection_age},
        {"max-connection-age-grace", &options.connections.max_connection_age_grace},
        {"keepalive-time", &options.connections.keepalive_time},
        {"keepalive-timeout", &options.connections.keepalive_timeout},
        {"dock-idle-timeout", &options.docking.idle_timeout},
        {"dock-resume-grace", &options.docking.resume_grace}};
    for (const auto& [flag, target] : seconds_flags) {
      if (name != flag) continue;
      StatusOr<double> v = ParseDouble(name, value);
      if (!v.ok()) return v.status();
      *target = *v;
    }
  }
  if (std::string error; !options.IsValid(&error)) return Status::InvalidArgument(error);
  return result;
}

std::string ServerUsage() { return kUsage; }

}  // namespace palletdock::server
