#include "client/palletctl/tls_flags.h"

#include <string>

namespace palletdock::palletctl {

StatusOr<client::TlsOptions> TlsFromFlags(const CommandLine& flags) {
  client::TlsOptions tls;
  const std::string ca = flags.Value("tls-ca").value_or("");
  const std::string cert = flags.Value("tls-cert").value_or("");
  const std::string key = flags.Value("tls-key").value_or("");
  if (cert.empty() != key.empty())
    return Status::InvalidArgument(cert.empty() ? "--tls-key needs --tls-cert"
                                                : "--tls-cert needs --tls-key");
  const grpc::Status read = client::ReadTlsFiles(ca, cert, key, &tls);
  if (!read.ok()) return Status::InvalidArgument("--tls-*: " + read.error_message());
  if (flags.Has("tls-server-name")) {
    if (!tls.enabled) return Status::InvalidArgument("--tls-server-name needs --tls-ca");
    tls.server_name = *flags.Value("tls-server-name");
  }
  return tls;
}

}  // namespace palletdock::palletctl
