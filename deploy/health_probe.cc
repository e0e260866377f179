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

namespace {

constexpr char kUsage[] =
    "usage: palletdock-health-probe [--tls-ca FILE [--tls-cert FILE --tls-key FILE]\n"
    "                               [--tls-server-name NAME]] [HOST:PORT] [TIMEOUT_SECONDS]\n"
    "Exit 0 if grpc.health.v1 says SERVING, 1 if NOT_SERVING or unreachable, 2 for bad\n"
    "arguments. Defaults 127.0.0.1:50051 and 3 seconds.\n"
    "  --tls-ca FILE           TLS: CA certificates (PEM) of the server's certificate\n"
    "  --tls-cert, --tls-key   client certificate and key (PEM) when the server wants one\n"
    "  --tls-server-name NAME  the name in the server's certificate, when not HOST\n";

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> positional;
  std::string ca, cert, key, server_name;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help") {
      std::fputs(kUsage, stdout);
      return 0;
    }
    std::string* value = arg == "--tls-ca"            ? &ca
                         : arg == "--tls-cert"        ? &cert
                         : arg == "--tls-key"         ? &key
                         : arg == "--tls-server-name" ? &server_name
                                                      : nullptr;
    if (value == nullptr && arg.rfind("--", 0) == 0) {
      std::fprintf(stderr, "palletdock-health-probe: unknown option %s\n%s", arg.c_str(), kUsage);
      return 2;
    }
    if (value == nullptr) {
      positional.push_back(arg);
    } else if (i + 1 < argc) {
      *value = argv[++i];
    } else {
      std::fprintf(stderr, "palletdock-health-probe: %s needs a value\n", arg.c_str());
      return 2;
    }
  }
  if (positional.size() > 2) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  const std::string target = !positional.empty() ? positional[0] : "127.0.0.1:50051";
  double timeout = 3.0;
  if (positional.size() > 1) {
    char* end = nullptr;
    timeout = std::strtod(positional[1].c_str(), &end);
    if (*end != '\0' || !(timeout > 0.0 && timeout <= 600.0)) {
      std::fprintf(stderr, "palletdock-health-probe: TIMEOUT_SECONDS: not in (0, 600]: '%s'\n",
                   positional[1].c_str());
      return 2;
    }
  }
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
