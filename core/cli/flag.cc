#include "core/cli/flag.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "core/common/number_text.h"

namespace palletdock::cli {
namespace {

// Joins two words for Wrap, a space again afterwards.
constexpr char kJoin = '\x01';

}  // namespace

std::string FormatNumber(double value) { return palletdock::FormatNumber(value); }

std::string DefaultNote(const std::string& default_text) {
  const char c = default_text[0];
  const bool number = (c >= '0' && c <= '9') || c == '-' || c == '.';
  return (number ? " (default " : " (default: ") + default_text + ")";
}

std::string Wrap(const std::string& text, int first_column, int indent, int width) {
  std::string out;
  int column = first_column;
  bool line_empty = true;
  std::istringstream lines(text);
  std::string line;
  bool first_line = true;
  while (std::getline(lines, line)) {
    if (!first_line) {
      out += "\n" + std::string(indent, ' ');
      column = indent;
      line_empty = true;
    }
    first_line = false;
    std::istringstream words(line);
    std::string word;
    while (words >> word) {
      const int needed = static_cast<int>(word.size()) + (line_empty ? 0 : 1);
      if (!line_empty && column + needed > width) {
        out += "\n" + std::string(indent, ' ');
        column = indent;
        line_empty = true;
      }
      if (!line_empty) {
        out += ' ';
        ++column;
      }
      out += word;
      column += static_cast<int>(word.size());
      line_empty = false;
    }
  }
  return out;
}

std::string FlagHelp(const std::vector<Flag>& flags, int width, int max_column) {
  auto left = [](const Flag& f) {
    return "  --" + f.name + (f.is_switch() ? "" : " " + f.value_name);
  };
  int column = 0;
  for (const Flag& f : flags) {
    const int w = static_cast<int>(left(f).size()) + 2;
    if (w <= max_column) column = std::max(column, w);
  }
  if (column == 0) column = max_column;
  std::string out;
  for (const Flag& f : flags) {
    std::string line = left(f);
    line += std::string(std::max<int>(2, column - static_cast<int>(line.size())), ' ');
    std::string help = f.help;
    if (!f.default_text.empty()) {
      // "(default" stays on the line of the value it introduces.
      std::string note = DefaultNote(f.default_text);
      note[note.find(' ', 1)] = kJoin;
      help += note;
    }
    std::string wrapped = Wrap(help, static_cast<int>(line.size()), column, width);
    std::replace(wrapped.begin(), wrapped.end(), kJoin, ' ');
    out += line + wrapped + "\n";
  }
  return out;
}

}  // namespace palletdock::cli
