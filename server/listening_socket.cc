#include "server/listening_socket.h"

#include <netdb.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace palletdock::server {

StatusOr<int> BindListeningSocket(const std::string& address, const std::string& field,
                                  const std::string& flag) {
  const size_t colon = address.rfind(':');
  std::string host = colon == std::string::npos ? address : address.substr(0, colon);
  const std::string port = colon == std::string::npos ? "" : address.substr(colon + 1);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']')
    host = host.substr(1, host.size() - 2);
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE | AI_NUMERICSERV;
  addrinfo* found = nullptr;
  if (const int error =
          getaddrinfo(host.empty() ? nullptr : host.c_str(), port.c_str(), &hints, &found);
      error != 0 || found == nullptr)
    return Status::FailedPrecondition(field + ": cannot listen on " + address + ": " +
                                      gai_strerror(error));
  const int fd = socket(found->ai_family, found->ai_socktype | SOCK_CLOEXEC, found->ai_protocol);
  int saved_errno = errno;
  if (fd >= 0) {
    const int on = 1;
    setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &on, sizeof(on));
    if (found->ai_family == AF_INET6) setsockopt(fd, IPPROTO_IPV6, IPV6_V6ONLY, &on, sizeof(on));
    if (bind(fd, found->ai_addr, found->ai_addrlen) == 0 && listen(fd, 128) == 0) {
      freeaddrinfo(found);
      return fd;
    }
    saved_errno = errno;
    close(fd);
  }
  freeaddrinfo(found);
  const std::string prefix = field + ": cannot listen on " + address + ": ";
  if (saved_errno == EADDRINUSE)
    return Status::FailedPrecondition(prefix +
                                      "the port is in use (another palletdockd?); stop that one "
                                      "or pick another with " +
                                      flag + " HOST:PORT (port 0 picks a free one)");
  if (saved_errno == EADDRNOTAVAIL)
    return Status::FailedPrecondition(prefix + "not an address of this machine");
  if (saved_errno == EACCES)
    return Status::FailedPrecondition(prefix + "permission denied (ports below 1024 need root)");
  return Status::FailedPrecondition(prefix + std::strerror(saved_errno));
}

Status CheckCanListen(const std::string& address, const std::string& field,
                      const std::string& flag) {
  if (address.rfind("unix:", 0) == 0) return Status::Ok();
  if (address.size() >= 2 && address.compare(address.size() - 2, 2, ":0") == 0) return Status::Ok();
  StatusOr<int> fd = BindListeningSocket(address, field, flag);
  if (!fd.ok()) return fd.status();
  close(*fd);
  return Status::Ok();
}

}  // namespace palletdock::server
