#ifndef PALLETDOCK_CLIENT_PALLETCTL_COMMAND_LINE_H_
#define PALLETDOCK_CLIENT_PALLETCTL_COMMAND_LINE_H_

#include <optional>
#include <string>
#include <vector>

#include "core/cli/command_line.h"
#include "core/cli/flag.h"
#include "core/common/status.h"

namespace palletdock::palletctl {

using cli::CommandLine;
using cli::Flag;

// One palletctl command's command line, the single place its flags are
// named: the parser accepts exactly `flags` (plus --help, and for commands
// with a --server flag the TLS flags), and `--help` prints `synopsis`, the
// flags' help rendered from the table, then `epilogue`.
struct CommandSpec {
  const char* name;      // "plan", "calibrate colour": for messages
  const char* synopsis;  // "usage: palletctl plan ..." and what it does, ending in "\n\n"
  std::vector<Flag> flags;
  const char* epilogue = "";  // after the flags, e.g. "\nExit status: ...\n"
};

// The text of `palletctl NAME --help`.
std::string Usage(const CommandSpec& spec);

// Checks a --server value: HOST:PORT, [IPV6]:PORT, or one of gRPC's target
// forms (unix:PATH, dns:, ipv4:, ipv6:). The error names the flag.
Status CheckServerAddress(const std::string& address);

// The common start of every sub-command: parses `args` against the table of
// `spec` into `out`. Returns an exit status when the command is already
// done: bad flags (message on stderr, exit 2) or --help (usage on stdout,
// exit 0) or a --server value that CheckServerAddress refuses (exit 2);
// nullopt when the command should go on.
std::optional<int> ParseCommandLine(const CommandSpec& spec, const std::vector<std::string>& args,
                                    CommandLine* out);

}  // namespace palletdock::palletctl

#endif  // PALLETDOCK_CLIENT_PALLETCTL_COMMAND_LINE_H_
