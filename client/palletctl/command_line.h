#ifndef PALLETDOCK_CLIENT_PALLETCTL_COMMAND_LINE_H_
#define PALLETDOCK_CLIENT_PALLETCTL_COMMAND_LINE_H_

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/common/status.h"

namespace palletdock::palletctl {

// The flags and positional arguments of one sub-command. Flags are
// "--name value", "--name=value" or, for switches, "--name". Anything not
// starting with "--" is positional; "--" ends the flags.
class CommandLine {
 public:
  // `value_flags` take a value, `switches` do not; any other flag is an error
  // naming it.
  static StatusOr<CommandLine> Parse(const std::vector<std::string>& args,
                                     const std::set<std::string>& value_flags,
                                     const std::set<std::string>& switches);

  bool Has(const std::string& flag) const { return values_.count(flag) > 0; }
  std::optional<std::string> Value(const std::string& flag) const;
  const std::vector<std::string>& positional() const { return positional_; }

  // Typed values; errors name the flag. `fallback` when the flag is absent.
  StatusOr<double> Double(const std::string& flag, double fallback) const;
  StatusOr<long long> Integer(const std::string& flag, long long fallback) const;
  // "a,b,c,..." with exactly `count` finite numbers. The items at the
  // 0-based positions `angles` are angles: radians, or degrees with an
  // explicit suffix ("82.2deg", returned in radians). A bare angle of more
  // than 2 pi in magnitude is still taken as radians, with a warning on
  // stderr (once per flag) that it looks like degrees.
  StatusOr<std::vector<double>> Doubles(const std::string& flag, size_t count,
                                        const std::vector<size_t>& angles = {}) const;

 private:
  std::map<std::string, std::string> values_;
  mutable std::set<std::string> warned_;
  std::vector<std::string> positional_;
};

// Checks a --server value: HOST:PORT, [IPV6]:PORT, or one of gRPC's target
// forms (unix:PATH, dns:, ipv4:, ipv6:). The error names the flag.
Status CheckServerAddress(const std::string& address);

// The common start of every sub-command: parses `args` (adding the --help
// switch, and for commands with a --server flag --tls-ca, --tls-cert,
// --tls-key and --tls-server-name, whose help follows `usage`) into `out`. Returns an exit status
// when the command is already done: bad flags (message on stderr, exit 2) or --help (usage on
// stdout, exit 0) or a --server value that CheckServerAddress refuses (exit
// 2); nullopt when the command should go on.
std::optional<int> ParseCommandLine(const char* command, const std::vector<std::string>& args,
                                    const std::set<std::string>& value_flags,
                                    std::set<std::string> switches, const char* usage,
                                    CommandLine* out);

}  // namespace palletdock::palletctl

#endif  // PALLETDOCK_CLIENT_PALLETCTL_COMMAND_LINE_H_
