#ifndef PALLETDOCK_SERVER_HTTP_ENDPOINT_H_
#define PALLETDOCK_SERVER_HTTP_ENDPOINT_H_

#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "core/common/status.h"

struct mg_context;
struct mg_connection;

namespace palletdock::server {

struct HttpRequest {
  std::string method;  // "GET", "HEAD", ...
  std::string path;    // "/metrics"
  std::string query;   // after '?', or ""
};

struct HttpResponse {
  int status = 200;
  std::string content_type = "text/plain; charset=utf-8";
  std::string body;
};

// palletdockd's HTTP listener (Prometheus scrapes /metrics; later pages).
// Every request, whatever its path or method, reaches one handler of ours,
// which answers a registered page or writes 404 / 405 itself: civetweb's own
// error answer for an unknown path crashed the server (SIGSEGV inside
// mg_send_http_error on `GET /`), so civetweb never answers a request that
// it could parse. Requests it cannot parse it refuses with 400 (that path
// is not the crashing one; tests/server/hardening_integration_test.cc sends
// such junk).
class HttpEndpoint {
 public:
  using Page = std::function<HttpResponse(const HttpRequest&)>;

  // Listens on `address` (HOST:PORT, port 0 picks one) with `threads`
  // connection threads. A busy address is kFailedPrecondition with
  // civetweb's reason ("cannot bind to 127.0.0.1:9464: Address already in
  // use").
  static StatusOr<std::unique_ptr<HttpEndpoint>> Start(const std::string& address, int threads);
  ~HttpEndpoint();

  HttpEndpoint(const HttpEndpoint&) = delete;
  HttpEndpoint& operator=(const HttpEndpoint&) = delete;

  // Serves `page` for GET and HEAD of exactly `path`; any thread, any time.
  void AddPage(const std::string& path, Page page);

  int port() const { return port_; }

  // What a request gets (exposed for tests without a socket).
  HttpResponse Answer(const HttpRequest& request) const;

 private:
  HttpEndpoint() = default;
  static int HandleRequest(mg_connection* connection, void* endpoint);

  mg_context* context_ = nullptr;
  int port_ = 0;
  mutable std::mutex mutex_;
  std::map<std::string, Page> pages_;
};

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_HTTP_ENDPOINT_H_
