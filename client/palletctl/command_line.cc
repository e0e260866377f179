#include "client/palletctl/command_line.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <utility>

#include "client/palletctl/commands.h"
#include "core/geometry/angle.h"

namespace palletdock::palletctl {
namespace {

bool ParseDouble(const std::string& text, double* out) {
  if (text.empty()) return false;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (errno != 0 || end != text.c_str() + text.size() || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

constexpr char kTlsUsage[] =
    "\nTLS towards --server (plaintext without these):\n"
    "  --tls-ca FILE           CA certificates (PEM) the server's certificate must chain to\n"
    "                          (default with --tls-cert: the system's roots)\n"
    "  --tls-cert FILE         client certificate (PEM) for mutual TLS; a truck's has\n"
    "                          subject CN 'truck:ID' and may only act for truck ID\n"
    "  --tls-key FILE          the client certificate's private key (PEM)\n"
    "  --tls-server-name NAME  check the server certificate for NAME instead of the\n"
    "                          --server host\n";

}  // namespace

Status CheckServerAddress(const std::string& address) {
  const std::string example = " (give HOST:PORT, e.g. 127.0.0.1:50051)";
  // gRPC's own target forms ("unix:/run/palletdock.sock", "dns:///host:443",
  // "ipv4:10.0.0.1:50051") are passed through as they are.
  for (const char* scheme : {"unix:", "unix-abstract:", "dns:", "ipv4:", "ipv6:"}) {
    if (address.rfind(scheme, 0) == 0) return Status::Ok();
  }
  if (address.empty()) return Status::InvalidArgument("--server: empty" + example);
  size_t port_at;
  if (address[0] == '[') {
    const size_t close = address.find(']');
    if (close == std::string::npos)
      return Status::InvalidArgument("--server: '" + address + "': unclosed '['" + example);
    if (close + 1 >= address.size() || address[close + 1] != ':')
      return Status::InvalidArgument("--server: '" + address + "' has no port" + example);
    port_at = close + 2;
  } else {
    const size_t colon = address.rfind(':');
    if (colon == std::string::npos)
      return Status::InvalidArgument("--server: '" + address + "' has no port" + example);
    if (address.find(':') != colon)
      return Status::InvalidArgument("--server: '" + address +
                                     "': write an IPv6 address in brackets, [::1]:50051");
    if (colon == 0)
      return Status::InvalidArgument("--server: '" + address + "' has no host" + example);
    port_at = colon + 1;
  }
  const std::string port = address.substr(port_at);
  if (port.empty())
    return Status::InvalidArgument("--server: '" + address + "' has no port" + example);
  if (port.size() > 5 || port.find_first_not_of("0123456789") != std::string::npos ||
      std::stoi(port) < 1 || std::stoi(port) > 65535)
    return Status::InvalidArgument("--server: '" + address + "': port '" + port +
                                   "' is not a number in [1, 65535]");
  return Status::Ok();
}

StatusOr<CommandLine> CommandLine::Parse(const std::vector<std::string>& args,
                                         const std::set<std::string>& value_flags,
                                         const std::set<std::string>& switches) {
  CommandLine cl;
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
    if (switches.count(name)) {
      if (value) return Status::InvalidArgument("--" + name + " takes no value");
      cl.values_[name] = "";
    } else if (value_flags.count(name)) {
      if (!value) {
        if (i + 1 >= args.size()) return Status::InvalidArgument("--" + name + " needs a value");
        value = args[++i];
      }
      cl.values_[name] = *value;
    } else {
      return Status::InvalidArgument("unknown option --" + name + " (see --help)");
    }
  }
  return cl;
}

std::optional<std::string> CommandLine::Value(const std::string& flag) const {
  const auto it = values_.find(flag);
  if (it == values_.end()) return std::nullopt;
  return it->second;
}

StatusOr<double> CommandLine::Double(const std::string& flag, double fallback) const {
  const auto text = Value(flag);
  if (!text) return fallback;
  double v = 0.0;
  if (!ParseDouble(*text, &v))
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
    if (!ParseDouble(item, &v))
      return Status::InvalidArgument(
          "--" + flag + ": '" + item + (in_degrees ? "deg" : "") + "' is not a finite number" +
          (is_angle ? " (an angle: radians, or degrees as 82.2deg)" : ""));
    if (in_degrees) {
      v = DegToRad(v);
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

std::optional<int> ParseCommandLine(const char* command, const std::vector<std::string>& args,
                                    const std::set<std::string>& value_flags,
                                    std::set<std::string> switches, const char* usage,
                                    CommandLine* out) {
  switches.insert("help");
  const bool has_server = value_flags.count("server") > 0;
  std::set<std::string> all_value_flags = value_flags;
  if (has_server) all_value_flags.insert({"tls-ca", "tls-cert", "tls-key", "tls-server-name"});
  StatusOr<CommandLine> parsed = CommandLine::Parse(args, all_value_flags, switches);
  if (!parsed.ok()) {
    std::fprintf(stderr, "palletctl %s: %s\n", command, parsed.status().message().c_str());
    return kExitBadInput;
  }
  if (parsed->Has("help")) {
    std::fputs(usage, stdout);
    if (has_server) std::fputs(kTlsUsage, stdout);
    return kExitOk;
  }
  if (has_server && parsed->Has("server")) {
    if (Status s = CheckServerAddress(*parsed->Value("server")); !s.ok()) {
      std::fprintf(stderr, "palletctl %s: %s\n", command, s.message().c_str());
      return kExitBadInput;
    }
  }
  *out = std::move(*parsed);
  return std::nullopt;
}

}  // namespace palletdock::palletctl
