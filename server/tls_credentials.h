#ifndef PALLETDOCK_SERVER_TLS_CREDENTIALS_H_
#define PALLETDOCK_SERVER_TLS_CREDENTIALS_H_

#include <grpcpp/grpcpp.h>

#include <memory>

#include "core/common/status.h"
#include "server/server_options.h"

namespace palletdock::server {

// The gRPC port's credentials: TLS from the PEM files of `tls` (requiring and
// verifying client certificates when it has a client CA), plaintext when TLS
// is off. A file that cannot be read or holds no PEM is an error naming the
// config key and the file.
StatusOr<std::shared_ptr<grpc::ServerCredentials>> MakeServerCredentials(const TlsOptions& tls);

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_TLS_CREDENTIALS_H_
