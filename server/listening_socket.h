#ifndef PALLETDOCK_SERVER_LISTENING_SOCKET_H_
#define PALLETDOCK_SERVER_LISTENING_SOCKET_H_

#include <string>

#include "core/common/status.h"

namespace palletdock::server {

// A TCP socket bound to `address` (HOST:PORT or [V6]:PORT; port 0 picks one)
// and listening (SO_REUSEADDR, never SO_REUSEPORT), or one clear error that
// names `field` and, for a busy port, says so and what to do ("listen
// (--listen): cannot listen on 127.0.0.1:50051: the port is in use (another
// palletdockd?); stop that one or pick another with --listen HOST:PORT ...").
StatusOr<int> BindListeningSocket(const std::string& address, const std::string& field,
                                  const std::string& flag);

// The same check for a listener another library opens (gRPC's): binds and
// closes again, so that a busy port is this one line and not the library's
// internal log lines. Ok for unix:PATH and port 0.
Status CheckCanListen(const std::string& address, const std::string& field,
                      const std::string& flag);

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_LISTENING_SOCKET_H_
