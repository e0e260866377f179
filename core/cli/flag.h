#ifndef PALLETDOCK_CORE_CLI_FLAG_H_
#define PALLETDOCK_CORE_CLI_FLAG_H_

#include <string>
#include <utility>
#include <vector>

namespace palletdock::cli {

// One command-line flag, written once: the parser takes its name and whether
// it has a value from here, and the help text is rendered from it, so a flag
// cannot be accepted without being documented or documented under another
// name. Each program (palletdockd, every palletctl command, the health probe)
// keeps one table of these.
struct Flag {
  Flag(std::string name, std::string value_name, std::string help, std::string default_text = "")
      : name(std::move(name)),
        value_name(std::move(value_name)),
        help(std::move(help)),
        default_text(std::move(default_text)) {}

  std::string name;        // without the leading "--"
  std::string value_name;  // "FILE", "M", "HOST:PORT"; empty for a switch (no value)
  // What it does, with its unit. Wrapped to the help's width; '\n' forces a
  // line break.
  std::string help;
  // Shown as " (default 0.3)" or " (default: words)" after the help; empty
  // shows none.
  std::string default_text;

  bool is_switch() const { return value_name.empty(); }
};

// "0.3", "10", "16777216", "1e-06": the shortest form that reads back as
// `value` (for defaults in help text).
std::string FormatNumber(double value);

// " (default 0.3)", " (default: the shipped model)": the note a help line
// ends with (`default_text` not empty).
std::string DefaultNote(const std::string& default_text);

// The help lines of `flags`, one block per flag:
//   "  --name VALUE   help text wrapped at `width` columns (default D)".
// The help column is the widest "--name VALUE" plus two, at most
// `max_column`; longer flags start their help two spaces after the name.
std::string FlagHelp(const std::vector<Flag>& flags, int width = 92, int max_column = 32);

// `text` wrapped to lines of at most `width` columns, every line after the
// first indented by `indent` columns (words longer than a line are kept
// whole); '\n' in `text` forces a break.
std::string Wrap(const std::string& text, int first_column, int indent, int width);

}  // namespace palletdock::cli

#endif  // PALLETDOCK_CORE_CLI_FLAG_H_
