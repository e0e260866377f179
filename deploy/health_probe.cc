// palletdock-health-probe: exits 0 when palletdockd's grpc.health.v1 check
// answers SERVING. Debian packages no grpc_health_probe and palletctl has no
// health command, so the container's HEALTHCHECK (and anything else without
// Kubernetes' native gRPC probe, e.g. an exec probe of a TLS server) uses
// this, through the client library's CheckHealth rather than another
// hand-written health call.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "client/lib/palletdock_client.h"
#include "core/cli/command_line.h"
#include "core/cli/flag.h"

namespace {

using palletdock::cli::Flag;

constexpr char kSynopsis[] =
    "usage: palletdock-health-probe [--tls-ca FILE [--tls-cert FILE --tls-key FILE]\n"
    "                               [--tls-server-name NAME]] [HOST:PORT] [TIMEOUT_SECONDS]\n"
    "Exit 0 if grpc.health.v1 says SERVING, 1 if NOT_SERVING or unreachable, 2 for bad\n"
    "arguments. Defaults 127.0.0.1:50051 and 3 seconds (at most 600).\n";

constexpr char kDefaultTarget[] = "127.0.0.1:50051";
constexpr double kDefaultTimeout = 3.0;  // s

// The probe's flags: the parser takes these, --help prints them.
const std::vector<Flag>& ProbeFlags() {
  static const std::vector<Flag> flags = {
      {"tls-ca", "FILE", "TLS: CA certificates (PEM) of the server's certificate"},
      {"tls-cert", "FILE", "client certificate (PEM) when the server wants one"},
      {"tls-key", "FILE", "the client certificate's private key (PEM)"},
      {"tls-server-name", "NAME", "the name in the server's certificate, when not HOST"},
      {"help", "", "this text"},
  };
  return flags;
}

std::string Usage() { return kSynopsis + palletdock::cli::FlagHelp(ProbeFlags()); }

}  // namespace

int main(int argc, char** argv) {
  const palletdock::StatusOr<palletdock::cli::CommandLine> flags =
      palletdock::cli::CommandLine::Parse(std::vector<std::string>(argv + 1, argv + argc),
                                          ProbeFlags());
  if (!flags.ok()) {
    std::fprintf(stderr, "palletdock-health-probe: %s\n%s", flags.status().message().c_str(),
                 Usage().c_str());
    return 2;
  }
  if (flags->Has("help")) {
    std::fputs(Usage().c_str(), stdout);
    return 0;
  }
  const std::vector<std::string>& positional = flags->positional();
  if (positional.size() > 2) {
    std::fputs(Usage().c_str(), stderr);
    return 2;
  }
  const std::string target = !positional.empty() ? positional[0] : kDefaultTarget;
  double timeout = kDefaultTimeout;
  if (positional.size() > 1) {
    if (!palletdock::cli::ParseFiniteDouble(positional[1], &timeout) ||
        !(timeout > 0.0 && timeout <= 600.0)) {
      std::fprintf(stderr, "palletdock-health-probe: TIMEOUT_SECONDS: not in (0, 600]: '%s'\n",
                   positional[1].c_str());
      return 2;
    }
  }
  const std::string ca = flags->Value("tls-ca").value_or("");
  const std::string cert = flags->Value("tls-cert").value_or("");
  const std::string key = flags->Value("tls-key").value_or("");
  const std::string server_name = flags->Value("tls-server-name").value_or("");
  palletdock::client::TlsOptions tls;
  if (const grpc::Status read = palletdock::client::ReadTlsFiles(ca, cert, key, &tls); !read.ok()) {
    std::fprintf(stderr, "palletdock-health-probe: %s\n", read.error_message().c_str());
    return 2;
  }
  if (!server_name.empty() && !tls.enabled) {
    std::fprintf(stderr, "palletdock-health-probe: --tls-server-name needs --tls-ca\n");
    return 2;
  }
  tls.server_name = server_name;
  palletdock::client::PalletdockClient client(target, tls);
  bool serving = false;
  const grpc::Status status = client.CheckHealth(&serving, timeout);
  if (!status.ok()) {
    std::fprintf(stderr, "palletdock-health-probe: %s: %s\n", target.c_str(),
                 status.error_message().c_str());
    return 1;
  }
  if (!serving) {
    std::fprintf(stderr, "palletdock-health-probe: %s: NOT_SERVING\n", target.c_str());
    return 1;
  }
  return 0;
}
