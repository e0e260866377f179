#include "client/palletctl/command_line.h"

#include <cstdio>
#include <utility>

#include "client/palletctl/commands.h"

namespace palletdock::palletctl {
namespace {

const std::vector<Flag>& TlsFlags() {
  static const std::vector<Flag> flags = {
      {"tls-ca", "FILE",
       "CA certificates (PEM) the server's certificate must chain to (default with --tls-cert: "
       "the system's roots)"},
      {"tls-cert", "FILE",
       "client certificate (PEM) for mutual TLS; a truck's has subject CN 'truck:ID' and may "
       "only act for truck ID"},
      {"tls-key", "FILE", "the client certificate's private key (PEM)"},
      {"tls-server-name", "NAME",
       "check the server certificate for NAME instead of the --server host"},
  };
  return flags;
}

std::string TlsUsage() {
  return "\nTLS towards --server (plaintext without these):\n" + cli::FlagHelp(TlsFlags());
}

const Flag kHelpFlag{"help", "", "this text"};

bool HasServerFlag(const std::vector<Flag>& flags) {
  for (const Flag& f : flags) {
    if (f.name == "server") return true;
  }
  return false;
}

// Parses against `table` (which holds --help, and the TLS flags when
// `has_server`), prints `usage` for --help.
std::optional<int> Parse(const char* command, const std::vector<std::string>& args,
                         const std::vector<Flag>& table, bool has_server, const std::string& usage,
                         CommandLine* out) {
  StatusOr<CommandLine> parsed = CommandLine::Parse(args, table);
  if (!parsed.ok()) {
    std::fprintf(stderr, "palletctl %s: %s\n", command, parsed.status().message().c_str());
    return kExitBadInput;
  }
  if (parsed->Has("help")) {
    std::fputs(usage.c_str(), stdout);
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

}  // namespace

std::string Usage(const CommandSpec& spec) {
  std::vector<Flag> flags = spec.flags;
  flags.push_back(kHelpFlag);
  std::string usage = std::string(spec.synopsis) + cli::FlagHelp(flags) + spec.epilogue;
  if (HasServerFlag(spec.flags)) usage += TlsUsage();
  return usage;
}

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

std::optional<int> ParseCommandLine(const CommandSpec& spec, const std::vector<std::string>& args,
                                    CommandLine* out) {
  const bool has_server = HasServerFlag(spec.flags);
  std::vector<Flag> table = spec.flags;
  table.push_back(kHelpFlag);
  if (has_server) table.insert(table.end(), TlsFlags().begin(), TlsFlags().end());
  return Parse(spec.name, args, table, has_server, Usage(spec), out);
}

}  // namespace palletdock::palletctl
