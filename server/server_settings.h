#ifndef PALLETDOCK_SERVER_SERVER_SETTINGS_H_
#define PALLETDOCK_SERVER_SERVER_SETTINGS_H_

#include <string>
#include <vector>

#include "core/cli/command_line.h"
#include "core/cli/flag.h"
#include "core/common/status.h"
#include "server/server_options.h"

namespace palletdock::v1 {
class ServerConfig;
}  // namespace palletdock::v1

namespace palletdock::server {

// palletdockd's settings, each declared once in the table of
// server_settings.cc: its flag, its config key (bound to the ServerConfig
// field of that name at compile time), the ServerOptions member it sets (a
// chain of member pointers), its range and unit, its help and default. The
// functions below are everything generated from that table.

// The flags palletdockd takes, in --help's order.
std::vector<cli::Flag> ServerFlags();

// Sets the option of `flag` from the command line; the value's range is
// checked ("--workers: must be in [0, 256], not 300").
Status ApplyServerFlag(const cli::CommandLine& flags, const std::string& flag,
                       ServerOptions* options);

// Whether the JSON text of a config file gives every key a value of the
// key's type where protobuf's JSON parser is lenient: a bool must be true or
// false (not "yes" or "1"), a list a list (not a bare string). Errors name
// the key.
Status CheckConfigJsonTypes(const std::string& json);

// Copies the keys set in `config` into `options`, each checked against its
// range ("limits.max_streams: must be in [1, 100000], not 0"). Lists
// (models.files) are left to the caller.
Status ApplyServerConfig(const v1::ServerConfig& config, ServerOptions* options);

// Whether every setting of `options` lies in its range; otherwise false and
// the message naming the config key. Relations between settings are
// ServerOptions::IsValid's.
bool CheckServerRanges(const ServerOptions& options, std::string* error);

// `palletdockd --help`: every flag and config key with its range and default.
std::string ServerUsage();

// The config keys and flags as the Markdown table of docs/operations.md
// (`palletdockd --print-config-table`; a test keeps the page in step).
std::string ServerConfigTable();

// Every config key palletdockd reads ("limits.max_streams"), in --help's
// order.
std::vector<std::string> ServerConfigKeys();

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_SERVER_SETTINGS_H_
