#ifndef PALLETDOCK_SERVER_HTTP_ENDPOINT_H_
#define PALLETDOCK_SERVER_HTTP_ENDPOINT_H_

#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "core/common/status.h"

struct MHD_Daemon;
struct MHD_Connection;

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

// How the listener treats connections: `threads` event-loop threads, an
// idle connection closed after `request_timeout_ms` without a byte, at most
// `max_connections` open at once; the Host names it answers besides IP
// literals and "localhost".
struct HttpEndpointOptions {
  int threads = 2;
  int request_timeout_ms = 10000;
  int max_connections = 128;
  std::vector<std::string> allowed_hosts;
};

// palletdockd's HTTP listener (Prometheus scrapes /metrics; the fleet page),
// on libmicrohttpd's event loop: a client that connects and sends nothing,
// drips its header or never reads holds a socket, not a thread, so scrapes
// stay fast whatever other clients do. Every request reaches one handler of
// ours, which answers a registered page, 404 or 405, and refuses itself what
// no page should get: protocol upgrades (WebSocket: 400), request lines that
// are not HTTP/1.x (400), paths with malformed escapes or control bytes
// (`/metrics%00`: 400) and Host headers that are not this server's names
// (421; DNS rebinding). Answers carry nosniff, a Content-Security-Policy with
// frame-ancestors 'none', and X-Frame-Options.
//
// It replaced civetweb, whose Debian build crashed the whole server on a
// WebSocket upgrade: that build's connection threads have 100 KiB stacks
// (civetweb's CMake default CIVETWEB_THREAD_STACK_SIZE = 102400), glibc
// carves every loaded library's static TLS out of each thread's stack
// (about 60 KiB in palletdockd: glog, metis, armadillo, gdal under Ceres and
// OpenCV), and civetweb's own error answer (handle_request's PATH_MAX
// buffers, mg_send_http_error_impl's 8 KiB buffer, vsnprintf) needs more
// than what is left: SIGSEGV, for any request civetweb answered itself
// (the WebSocket 404 of a server without WebSocket handlers, earlier `GET /`).
// civetweb's Debian build also has no IPv6 (`--metrics [::1]:0` failed).
class HttpEndpoint {
 public:
  using Page = std::function<HttpResponse(const HttpRequest&)>;

  // Listens on `address` (HOST:PORT or [V6]:PORT, port 0 picks one). A busy
  // address is kFailedPrecondition naming the flag, the address and a hint
  // ("metrics (--metrics): cannot listen on 127.0.0.1:9464: the port is in
  // use (another palletdockd?); ...").
  static StatusOr<std::unique_ptr<HttpEndpoint>> Start(const std::string& address,
                                                       const HttpEndpointOptions& options);
  static StatusOr<std::unique_ptr<HttpEndpoint>> Start(const std::string& address, int threads) {
    HttpEndpointOptions options;
    options.threads = threads;
    return Start(address, options);
  }
  ~HttpEndpoint();

  HttpEndpoint(const HttpEndpoint&) = delete;
  HttpEndpoint& operator=(const HttpEndpoint&) = delete;

  // Serves `page` for GET and HEAD of exactly `path`; any thread, any time.
  void AddPage(const std::string& path, Page page);

  int port() const { return port_; }

  // What a request gets (exposed for tests without a socket).
  HttpResponse Answer(const HttpRequest& request) const;

  // Whether a Host header value names this server: an IP literal (v4 or
  // [v6], any port), "localhost", or one of the allowed names. A browser
  // sends the name it resolved, so a page of another site that re-binds its
  // name to 127.0.0.1 (DNS rebinding) is refused.
  bool HostAllowed(const std::string& host) const;

 private:
  HttpEndpoint() = default;
  MHD_Daemon* daemon_ = nullptr;
  int port_ = 0;
  std::vector<std::string> allowed_hosts_;
  mutable std::mutex mutex_;
  std::map<std::string, Page> pages_;
};

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_HTTP_ENDPOINT_H_
