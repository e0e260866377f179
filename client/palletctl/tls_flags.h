#ifndef PALLETDOCK_CLIENT_PALLETCTL_TLS_FLAGS_H_
#define PALLETDOCK_CLIENT_PALLETCTL_TLS_FLAGS_H_

#include "client/lib/palletdock_client.h"
#include "client/palletctl/command_line.h"
#include "core/common/status.h"

namespace palletdock::palletctl {

// The TLS options of --tls-ca/--tls-cert/--tls-key/--tls-server-name, which
// ParseCommandLine accepts for every command with --server (plaintext
// without them); errors name the flag and the file.
StatusOr<client::TlsOptions> TlsFromFlags(const CommandLine& flags);

}  // namespace palletdock::palletctl

#endif  // PALLETDOCK_CLIENT_PALLETCTL_TLS_FLAGS_H_
