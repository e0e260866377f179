#ifndef PALLETDOCK_SERVER_SERVER_OPTIONS_H_
#define PALLETDOCK_SERVER_SERVER_OPTIONS_H_

#include <cstdint>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/docking/docking_session_options.h"
#include "core/localize/localizer_options.h"
#include "core/planning/path_solver.h"
#include "core/vision/colour_model.h"
#include "proto/convert/call_model.h"
#include "server/rate_limiter.h"

namespace palletdock::server {

// Input limits: larger input is refused with INVALID_ARGUMENT naming the
// field, before any work.
struct RequestLimits {
  int max_message_bytes = 16 << 20;
  int max_scans_per_request = 100;
  int max_beams_per_scan = 10000;
  int max_monte_carlo_samples = 1000;
  int max_streams = 200;
  // Dock sessions one connection may hold without mutual TLS (0: no limit).
  int max_streams_per_connection = 32;
  int max_image_bytes = 8 << 20;
  int max_image_pixels = 16 << 20;
  // Client models (model_definition): checked before any work, so that no
  // call can make the server build a distance field of hundreds of MB or run
  // a quadratic overlap check on 10^5 blocks.
  int max_model_blocks = 64;
  double max_model_extent = 3.0;           // m, the model's depth and width
  int max_distance_field_bytes = 8 << 20;  // the field one model needs
  // Distance fields kept for reuse (least recently used evicted beyond it).
  int64_t distance_field_cache_bytes = 64 << 20;
  // Dock stream camera images: encoded bytes of one image message, decoded
  // bytes one session keeps, and decoded bytes of every stream together (an
  // image that would exceed it is dropped and counted).
  int max_stream_image_bytes = 1 << 20;
  int64_t max_session_image_bytes = 32 << 20;
  int64_t max_image_memory_bytes = 256 << 20;
  // Model names and error messages echoed back are cut to this many bytes.
  int max_model_name_length = 128;
};

// TLS on the gRPC port (PEM files). With a client CA, mutual TLS: clients
// must present a certificate that CA signed (see tls_identity.h for what it
// says about the truck).
struct TlsOptions {
  std::string cert_file;
  std::string key_file;
  std::string client_ca_file;

  bool enabled() const { return !cert_file.empty(); }
  bool mutual() const { return !client_ca_file.empty(); }
};

// Per-truck token buckets (rate <= 0 disables one). `requests`: unary calls
// from a truck certificate and Dock stream opens; `stream_messages`: the
// messages of one truck's Dock stream after its start.
struct RateLimitOptions {
  RateLimit requests{20.0, 40.0};
  // 13 x a 25 Hz scan + 50 Hz odometry truck sustained; the burst holds a
  // whole unpaced simulated docking or a short fast replay (~650 messages).
  RateLimit stream_messages{1000.0, 2000.0};
};

// HTTP/2 connection lifetime: a connection older than max_connection_age is
// asked to go away (clients reconnect, and behind the headless Service
// re-resolve onto new pods); calls on it get the grace period to finish.
// Keepalive pings find dead peers (a truck that lost its network).
struct ConnectionOptions {
  double max_connection_age = 600.0;        // s, 0 = unlimited
  double max_connection_age_grace = 120.0;  // s, longer than a docking
  double keepalive_time = 60.0;             // s between server pings on idle connections
  double keepalive_timeout = 20.0;          // s without a ping answer before closing
  // s a new connection has to finish its handshake: TLS and the HTTP/2
  // preface and settings (a connection that sends nothing is closed then).
  double handshake_timeout = 10.0;
};

// Expensive Localize calls (WorkPool's expensive lane, docs/operations.md):
// estimated work above `work_units` beam evaluations runs on `threads` of
// its own, at most `queue_capacity` waiting. `work_units` 0: none is.
struct ExpensiveLaneOptions {
  double work_units = 200000.0;
  int threads = 1;
  int queue_capacity = 2;
};

// The Dock streams' transport: how long a broken stream's session is kept,
// and how long a silent stream is. The docking itself is
// DockingSessionOptions; config keys docking.resume_grace, docking.idle_timeout.
struct DockStreamOptions {
  // A session whose stream broke (network, or the call cancelled) is kept
  // this long for the truck to resume it (seconds).
  double resume_grace = 15.0;
  // A stream from which nothing arrived, or whose answer could not be
  // written, for this long is cancelled and its session aborted and freed
  // (seconds): a stalled or non-reading truck holds nothing for longer.
  double idle_timeout = 10.0;
};

// Everything palletdockd can be told; the defaults run a server with no
// configuration at all.
struct ServerOptions {
  std::string listen = "127.0.0.1:50051";
  std::string metrics = "127.0.0.1:9464";  // "" = no /metrics
  // The fleet page (/, /fleet.json) beside /metrics (docs/operations.md).
  bool fleet_page = true;
  // Host names (comma-separated) the metrics listener answers besides IP
  // literals and localhost; other Host headers get 421 (DNS rebinding).
  std::string metrics_hosts;
  int workers = 0;          // 0 = one per core
  int queue_capacity = -1;  // -1 = 4 per worker
  double drain_seconds = 10.0;
  TlsOptions tls;
  // Plaintext gRPC on an address other than loopback (refused by default).
  bool allow_insecure_plaintext = false;
  RateLimitOptions rate_limits;
  ConnectionOptions connections;
  RequestLimits limits;
  ExpensiveLaneOptions expensive_lane;
  LocalizerOptions localizer;
  // The Dock streams' dockings. Its planner is PlanPath's too (config keys
  // planner.*): one set of path limits for both RPCs, not a copy.
  DockingSessionOptions docking;
  DockStreamOptions dock_streams;
  // The vision filter's colour model for calls that send none: the file of
  // config key vision.colour_model_file (read at start), else the default.
  std::string colour_model_file;
  ColourModel colour_model = DefaultPalletColourModel();
  // Site models (config key models.files, flag --model-file), read at start:
  // calls name them as they name built-in models.
  std::vector<std::string> model_files;
  SiteModels site_models;

  // Workers and queue capacity with the "per core" defaults resolved.
  int EffectiveWorkers() const;
  int EffectiveQueueCapacity() const;

  // Every setting in its range (the settings table, server_settings.cc),
  // then the relations between settings and the core's own checks.
  bool IsValid(std::string* error) const;
};

// Whether `address` is HOST:PORT or [V6]:PORT with a port in [0, 65535]
// (or, when `allow_unix`, unix:PATH); otherwise false and an error naming
// `field` ("listen (--listen): '127.0.0.1' has no port; ...").
bool CheckListenAddress(const std::string& address, const std::string& field, bool allow_unix,
                        std::string* error);

// Whether `listen` (HOST:PORT, [V6]:PORT or unix:PATH) is reachable from
// this machine only.
bool IsLoopbackAddress(const std::string& listen);

// What the command line asked for.
struct ServerCommandLine {
  ServerOptions options;
  bool help = false;
  bool print_config_table = false;  // --print-config-table
};

// The defaults, then the config file of --config (JSON, message
// palletdock.v1.ServerConfig), then the other flags. Errors name the flag or
// the config key ("config.json: limits.max_scans_per_request: ..."); a value
// of the wrong type or out of its range is an error (server_settings.h).
StatusOr<ServerCommandLine> ParseServerCommandLine(const std::vector<std::string>& args);

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_SERVER_OPTIONS_H_
