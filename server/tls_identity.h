#ifndef PALLETDOCK_SERVER_TLS_IDENTITY_H_
#define PALLETDOCK_SERVER_TLS_IDENTITY_H_

#include <grpcpp/grpcpp.h>

#include <string>

namespace palletdock::server {

// A client certificate's subject common name "truck:ID" makes its holder the
// truck ID; any other verified certificate (a WMS, an operator's tool) is a
// client without a truck: it may make unary calls, but not open Dock streams.
inline constexpr char kTruckCommonNamePrefix[] = "truck:";

// Who is calling, from the call's TLS peer.
struct PeerIdentity {
  // A client certificate was presented and verified (mutual TLS).
  bool authenticated = false;
  // The certificate's subject CN ("" without one).
  std::string common_name;
  // The truck the certificate names ("" for a client without a truck).
  std::string truck_id;
};

PeerIdentity IdentityOf(const grpc::ServerContextBase& context);

// With mutual TLS (`mutual_tls`), the truck a call names must be the truck
// of the caller's certificate: PERMISSION_DENIED naming both otherwise, and
// for callers whose certificate names no truck. `field` is where the call
// names the truck ("start.truck_id"). Without mutual TLS every call passes.
grpc::Status CheckTruckIdentity(bool mutual_tls, const PeerIdentity& peer, const std::string& field,
                                const std::string& truck_id);

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_TLS_IDENTITY_H_
