#ifndef PALLETDOCK_SERVER_START_BANNER_H_
#define PALLETDOCK_SERVER_START_BANNER_H_

#include <string>

namespace palletdock::server {

// What palletdockd prints on stdout once it listens:
//   palletdockd listening on 127.0.0.1:50051, metrics on port 9464 (/metrics)
//   fleet page: http://127.0.0.1:9464/
//   call it with: ./build/client/palletctl localize --server 127.0.0.1:50051 REQUEST.json | ...
// The first line stays as it is (scripts and tests read the address from
// it). `metrics` is the --metrics address ("" = none), `metrics_port` the
// port it got; `palletctl` how to run palletctl from here (PalletctlCommand).
std::string StartBanner(const std::string& address, const std::string& metrics, int metrics_port,
                        bool fleet_page, const std::string& palletctl);

// How a user in this directory runs palletctl: "palletctl" when the one
// beside this palletdockd (an installed bin/) is on PATH; else the path to
// it, relative when under the working directory ("./build/client/palletctl"
// in the build tree, where it is ../client/palletctl from server/).
std::string PalletctlCommand();

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_START_BANNER_H_
