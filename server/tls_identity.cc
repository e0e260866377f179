#include "server/tls_identity.h"

#include <memory>

namespace palletdock::server {

PeerIdentity IdentityOf(const grpc::ServerContextBase& context) {
  PeerIdentity peer;
  const std::shared_ptr<const grpc::AuthContext> auth = context.auth_context();
  if (!auth || !auth->IsPeerAuthenticated()) return peer;
  peer.authenticated = true;
  const std::vector<grpc::string_ref> names = auth->FindPropertyValues("x509_common_name");
  if (names.empty()) return peer;
  peer.common_name.assign(names.front().data(), names.front().size());
  const std::string prefix = kTruckCommonNamePrefix;
  if (peer.common_name.size() > prefix.size() && peer.common_name.rfind(prefix, 0) == 0)
    peer.truck_id = peer.common_name.substr(prefix.size());
  return peer;
}

grpc::Status CheckTruckIdentity(bool mutual_tls, const PeerIdentity& peer, const std::string& field,
                                const std::string& truck_id) {
  if (!mutual_tls) return grpc::Status::OK;
  if (peer.truck_id.empty())
    return grpc::Status(grpc::StatusCode::PERMISSION_DENIED,
                        field + ": truck '" + truck_id + "' but the client certificate (CN '" +
                            peer.common_name +
                            "') names no truck; trucks need CN=" + kTruckCommonNamePrefix + "ID");
  if (peer.truck_id != truck_id)
    return grpc::Status(grpc::StatusCode::PERMISSION_DENIED,
                        field + ": truck '" + truck_id + "' but the client certificate is truck '" +
                            peer.truck_id + "'");
  return grpc::Status::OK;
}

}  // namespace palletdock::server
