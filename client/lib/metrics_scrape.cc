#include "client/lib/metrics_scrape.h"

#include <netdb.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cstdlib>
#include <sstream>

namespace palletdock::client {
namespace {

// Closes the descriptor on every path out.
struct Socket {
  int fd = -1;
  ~Socket() {
    if (fd >= 0) close(fd);
  }
};

}  // namespace

bool ScrapeMetrics(const std::string& host_port, std::string* text, std::string* error,
                   double timeout_seconds) {
  auto fail = [&](const std::string& message) {
    *error = message;
    return false;
  };
  const size_t colon = host_port.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == host_port.size())
    return fail("metrics address '" + host_port + "': expected HOST:PORT");
  std::string host = host_port.substr(0, colon);
  if (host.size() > 2 && host.front() == '[' && host.back() == ']')
    host = host.substr(1, host.size() - 2);  // [::1]:9464
  const std::string port = host_port.substr(colon + 1);
  addrinfo hints{};
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  if (const int e = getaddrinfo(host.c_str(), port.c_str(), &hints, &found); e != 0)
    return fail("metrics address '" + host_port + "': " + gai_strerror(e));
  Socket socket_fd;
  timeval timeout{};
  timeout.tv_sec = static_cast<time_t>(timeout_seconds);
  timeout.tv_usec = static_cast<suseconds_t>((timeout_seconds - timeout.tv_sec) * 1e6);
  for (const addrinfo* a = found; a != nullptr; a = a->ai_next) {
    const int fd = socket(a->ai_family, a->ai_socktype, a->ai_protocol);
    if (fd < 0) continue;
    setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof(timeout));
    setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &timeout, sizeof(timeout));
    if (connect(fd, a->ai_addr, a->ai_addrlen) == 0) {
      socket_fd.fd = fd;
      break;
    }
    close(fd);
  }
  freeaddrinfo(found);
  if (socket_fd.fd < 0) return fail("metrics: cannot connect to " + host_port);
  const std::string request =
      "GET /metrics HTTP/1.0\r\nHost: " + host + "\r\nConnection: close\r\n\r\n";
  if (write(socket_fd.fd, request.data(), request.size()) != static_cast<ssize_t>(request.size()))
    return fail("metrics: cannot send the request to " + host_port);
  std::string response;
  char buffer[16384];
  for (ssize_t n; (n = read(socket_fd.fd, buffer, sizeof(buffer))) > 0;) response.append(buffer, n);
  const size_t body = response.find("\r\n\r\n");
  if (body == std::string::npos) return fail("metrics: no complete HTTP answer from " + host_port);
  const std::string status_line = response.substr(0, response.find("\r\n"));
  if (status_line.find(" 200") == std::string::npos)
    return fail("metrics: " + host_port + " answered '" + status_line + "'");
  *text = response.substr(body + 4);
  return true;
}

double MetricSum(const std::string& text, const std::string& metric,
                 const std::vector<std::string>& labels) {
  double sum = 0.0;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    const size_t name_end = line.find_first_of("{ ");
    if (line.compare(0, name_end, metric) != 0 || name_end != metric.size()) continue;
    bool match = true;
    for (const std::string& label : labels) match = match && line.find(label) != std::string::npos;
    if (!match) continue;
    sum += std::atof(line.c_str() + line.rfind(' ') + 1);
  }
  return sum;
}

}  // namespace palletdock::client
