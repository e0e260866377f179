#include "server/tls_credentials.h"

#include <string>

#include "proto/convert/json_io.h"

namespace palletdock::server {
namespace {

// A certificate chain or CA bundle of a few hundred certificates fits; a
// device (/dev/zero) or a FIFO is refused before it is opened, so that start
// neither reads without end nor hangs.
constexpr size_t kMaxPemFileBytes = 1 << 20;

StatusOr<std::string> ReadPem(const std::string& key, const std::string& file) {
  StatusOr<std::string> text = ReadTextFile(file, kMaxPemFileBytes);
  if (!text.ok())
    return Status::InvalidArgument(key + ": cannot read '" + file +
                                   "': " + text.status().message());
  // gRPC would only say that the handshaker could not be created.
  if (text->find("-----BEGIN ") == std::string::npos)
    return Status::InvalidArgument(key + ": '" + file + "' holds no PEM block");
  return text;
}

}  // namespace

StatusOr<std::shared_ptr<grpc::ServerCredentials>> MakeServerCredentials(const TlsOptions& tls) {
  if (!tls.enabled()) return grpc::InsecureServerCredentials();
  StatusOr<std::string> cert = ReadPem("tls.cert_file", tls.cert_file);
  if (!cert.ok()) return cert.status();
  StatusOr<std::string> key = ReadPem("tls.key_file", tls.key_file);
  if (!key.ok()) return key.status();
  grpc::SslServerCredentialsOptions ssl(GRPC_SSL_DONT_REQUEST_CLIENT_CERTIFICATE);
  ssl.pem_key_cert_pairs.push_back({*key, *cert});
  if (tls.mutual()) {
    StatusOr<std::string> ca = ReadPem("tls.client_ca_file", tls.client_ca_file);
    if (!ca.ok()) return ca.status();
    ssl.pem_root_certs = *ca;
    ssl.client_certificate_request = GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY;
  }
  return grpc::SslServerCredentials(ssl);
}

}  // namespace palletdock::server
