#include "core/cli/command_line.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace palletdock::cli {
namespace {

constexpr double kPi = 3.14159265358979323846;

}  // namespace

bool ParseFiniteDouble(const std::string& text, double* out) {
  if (text.empty()) return false;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (errno != 0 || end != text.c_str() + text.size() || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

StatusOr<CommandLine> CommandLine::Parse(const std::vector<std::string>& args,
                                         const std::vector<Flag>& table, bool stop_at_help) {
  CommandLine cl;
  for (const Flag& f : table) cl.declared_.insert(f.name);
  auto find = [&table](const std::string& name) -> const Flag* {
    for (const Flag& f : table) {
      if (f.name == name) return &f;
    }
    return nullptr;
  };
  bool flags_done = false;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (flags_done || arg.rfind("--", 0) != 0) {
      cl.positional_.push_back(arg);
      continue;
    }
    if (arg == "--") {
      flags_done = true;
      continue;
    }
    std::string name = arg.substr(2);
    std::optional<std::string> value;
    if (const size_t eq = name.find('='); eq != std::string::npos) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
    }
    const Flag* flag = find(name);
    if (flag == nullptr)
      return Status::InvalidArgument("unknown option --" + name + " (see --help)");
    if (flag->is_switch()) {
      if (value) return Status::InvalidArgument("--" + name + " takes no value");
      cl.given_.emplace_back(name, "");
      if (stop_at_help && name == "help") break;
      continue;
    }
    if (!value) {
      if (i + 1 >= args.size()) return Status::InvalidArgument("--" + name + " needs a value");
      value = args[++i];
    }
    cl.given_.emplace_back(name, *value);
  }
  return cl;
}

void CommandLine::CheckDeclared(const std::string& flag) const {
  if (declared_.count(flag)) return;
  std::fprintf(stderr, "internal error: flag --%s is read but not in the command's flag table\n",
               flag.c_str());
  std::abort();
}

bool CommandLine::Has(const std::string& flag) const { return Value(flag).has_value(); }

std::optional<std::string> CommandLine::Value(const std::string& flag) const {
  CheckDeclared(flag);
  for (auto it = given_.rbegin(); it != given_.rend(); ++it) {
    if (it->first == flag) return it->second;
  }
  return std::nullopt;
}

std::vector<std::string> CommandLine::Values(const std::string& flag) const {
  CheckDeclared(flag);
  std::vector<std::string> values;
  for (const auto& [name, value] : given_) {
    if (name == flag) values.push_back(value);
  }
  return values;
}

StatusOr<double> CommandLine::Double(const std::string& flag, double fallback) const {
  const auto text = Value(flag);
  if (!text) return fallback;
  double v = 0.0;
  if (!ParseFiniteDouble(*text, &v))
    return Status::InvalidArgument("--" + flag + ": '" + *text + "' is not a finite number");
  return v;
}

StatusOr<long long> CommandLine::Integer(const std::string& flag, long long fallback) const {
  const auto text = Value(flag);
  if (!text) return fallback;
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(text->c_str(), &end, 10);
  if (text->empty() || errno != 0 || end != text->c_str() + text->size())
    return Status::InvalidArgument("--" + flag + ": '" + *text + "' is not an integer");
  return v;
}

StatusOr<std::vector<double>> CommandLine::Doubles(const std::string& flag, size_t count,
                                                   const std::vector<size_t>& angles) const {
  const auto text = Value(flag);
  if (!text) return Status::InvalidArgument("--" + flag + " is required");
  std::vector<double> values;
  size_t start = 0;
  while (true) {
    const size_t comma = text->find(',', start);
    std::string item =
        text->substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const bool is_angle = std::find(angles.begin(), angles.end(), values.size()) != angles.end();
    const bool in_degrees = item.size() > 3 && item.compare(item.size() - 3, 3, "deg") == 0;
    if (in_degrees) {
      if (!is_angle)
        return Status::InvalidArgument("--" + flag + ": '" + item + "': item " +
                                       std::to_string(values.size() + 1) +
                                       " is not an angle, so it takes no deg suffix");
      item.resize(item.size() - 3);
    }
    double v = 0.0;
    if (!ParseFiniteDouble(item, &v))
      return Status::InvalidArgument(
          "--" + flag + ": '" + item + (in_degrees ? "deg" : "") + "' is not a finite number" +
          (is_angle ? " (an angle: radians, or degrees as 82.2deg)" : ""));
    if (in_degrees) {
      v = v * kPi / 180.0;
    } else if (is_angle && std::abs(v) > 2.0 * kPi && warned_.insert(flag).second) {
      std::fprintf(stderr,
                   "palletctl: warning: --%s: angle %s is more than 2 pi, taken as radians (%.1f "
                   "deg); if you meant degrees, write %sdeg\n",
                   flag.c_str(), item.c_str(), v * 180.0 / kPi, item.c_str());
    }
    values.push_back(v);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (values.size() != count)
    return Status::InvalidArgument("--" + flag + ": expected " + std::to_string(count) +
                                   " comma-separated numbers, got " +
                                   std::to_string(values.size()));
  return values;
}

}  // namespace palletdock::cli
