#ifndef PALLETDOCK_CORE_CLI_COMMAND_LINE_H_
#define PALLETDOCK_CORE_CLI_COMMAND_LINE_H_

#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "core/cli/flag.h"
#include "core/common/status.h"

namespace palletdock::cli {

// The flags and positional arguments of one command line, parsed against
// the program's flag table (flag.h): the one parser of palletdockd,
// palletctl and palletdock-health-probe. Flags are "--name value",
// "--name=value" or, for switches, "--name". Anything not starting with
// "--" is positional; "--" ends the flags.
class CommandLine {
 public:
  // Errors: "unknown option --x (see --help)", "--x needs a value",
  // "--x takes no value". With `stop_at_help`, parsing ends at the first
  // --help (palletdockd's way: what follows it is not looked at).
  static StatusOr<CommandLine> Parse(const std::vector<std::string>& args,
                                     const std::vector<Flag>& table, bool stop_at_help = false);

  // Asking for a flag the table does not declare is a programming error (a
  // typo in the code reading the flags) and aborts, so the names read and
  // the names documented cannot drift apart unnoticed.
  bool Has(const std::string& flag) const;
  // The last value given for `flag`.
  std::optional<std::string> Value(const std::string& flag) const;
  // Every value given for `flag`, in command-line order.
  std::vector<std::string> Values(const std::string& flag) const;
  // Every flag given, in command-line order (a switch with value "").
  const std::vector<std::pair<std::string, std::string>>& given() const { return given_; }
  const std::vector<std::string>& positional() const { return positional_; }

  // Typed values; errors name the flag. `fallback` when the flag is absent.
  StatusOr<double> Double(const std::string& flag, double fallback) const;
  StatusOr<long long> Integer(const std::string& flag, long long fallback) const;
  // "a,b,c,..." with exactly `count` finite numbers. The items at the
  // 0-based positions `angles` are angles: radians, or degrees with an
  // explicit suffix ("82.2deg", returned in radians). A bare angle of more
  // than 2 pi in magnitude is still taken as radians, with a warning on
  // stderr (once per flag, "palletctl: warning: ...") that it looks like degrees.
  StatusOr<std::vector<double>> Doubles(const std::string& flag, size_t count,
                                        const std::vector<size_t>& angles = {}) const;

 private:
  void CheckDeclared(const std::string& flag) const;

  std::set<std::string> declared_;
  std::vector<std::pair<std::string, std::string>> given_;
  mutable std::set<std::string> warned_;
  std::vector<std::string> positional_;
};

// A finite number written wholly as one ("1e3", "-0.5"); false otherwise.
bool ParseFiniteDouble(const std::string& text, double* out);

}  // namespace palletdock::cli

#endif  // PALLETDOCK_CORE_CLI_COMMAND_LINE_H_
