#include "server/http_endpoint.h"

#include <arpa/inet.h>
#include <microhttpd.h>
#include <netdb.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <utility>

#include "server/listening_socket.h"
#include "server/log.h"

namespace palletdock::server {
namespace {

// Every response says what it is and may not be framed or sniffed: the fleet
// page loads only its own script and style (server/fleet_page/).
constexpr const char* kSecurityHeaders[][2] = {
    {"X-Content-Type-Options", "nosniff"},
    {"Content-Security-Policy",
     "default-src 'self'; img-src 'self' data:; frame-ancestors 'none'; base-uri 'none'; "
     "form-action 'none'"},
    {"X-Frame-Options", "DENY"},
    {"Referrer-Policy", "no-referrer"},
};

MHD_Result Queue(MHD_Connection* connection, const HttpResponse& answer) {
  MHD_Response* response = MHD_create_response_from_buffer(
      answer.body.size(), const_cast<char*>(answer.body.data()), MHD_RESPMEM_MUST_COPY);
  if (response == nullptr) return MHD_NO;
  MHD_add_response_header(response, "Content-Type", answer.content_type.c_str());
  for (const auto& header : kSecurityHeaders)
    MHD_add_response_header(response, header[0], header[1]);
  if (answer.status == 405) MHD_add_response_header(response, "Allow", "GET, HEAD");
  if (answer.status >= 400) MHD_add_response_header(response, "Connection", "close");
  const MHD_Result queued =
      MHD_queue_response(connection, static_cast<unsigned>(answer.status), response);
  MHD_destroy_response(response);
  return queued;
}

HttpResponse Refusal(int status, std::string text) {
  return HttpResponse{status, "text/plain; charset=utf-8", std::move(text) + "\n"};
}

// The path with its %XX escapes decoded, or false if an escape is malformed
// or decodes to a control byte (NUL included: "/metrics%00" is not /metrics).
bool DecodePath(const std::string& raw, std::string* path) {
  path->clear();
  for (size_t i = 0; i < raw.size(); ++i) {
    unsigned char c = static_cast<unsigned char>(raw[i]);
    if (c <= 0x20 || c == 0x7f) return false;  // "GET /met rics HTTP/1.1" too
    if (c == '%') {
      if (i + 2 >= raw.size()) return false;
      const std::string hex = raw.substr(i + 1, 2);
      if (hex.size() != 2 || !std::isxdigit(static_cast<unsigned char>(hex[0])) ||
          !std::isxdigit(static_cast<unsigned char>(hex[1])))
        return false;
      c = static_cast<unsigned char>(std::stoi(hex, nullptr, 16));
      i += 2;
    }
    if (c < 0x20 || c == 0x7f) return false;
    *path += static_cast<char>(c);
  }
  return true;
}

// libmicrohttpd leaves the path undecoded (see DecodePath).
size_t KeepEscapes(void*, MHD_Connection*, char* uri) { return std::strlen(uri); }

// libmicrohttpd's own complaints (an accept that failed at the fd limit, a
// connection refused at the connection limit) as log lines, at most one a
// second so that a flood does not flood the log.
void LogLibraryMessage(void*, const char* format, va_list arguments) {
  char text[256];
  std::vsnprintf(text, sizeof(text), format, arguments);
  std::string message = text;
  // A client's malformed request is its answer's business; what an operator
  // must see is the listener running out of something.
  const bool resource = message.find("accept") != std::string::npos ||
                        message.find("limit") != std::string::npos ||
                        message.find("open files") != std::string::npos ||
                        message.find("descriptor") != std::string::npos ||
                        message.find("memory") != std::string::npos;
  if (!resource) return;
  static std::atomic<int64_t> last_ms{-1000000};
  const int64_t now = std::chrono::duration_cast<std::chrono::milliseconds>(
                          std::chrono::steady_clock::now().time_since_epoch())
                          .count();
  int64_t last = last_ms.load();
  if (now - last < 1000 || !last_ms.compare_exchange_strong(last, now)) return;
  while (!message.empty() && (message.back() == '\n' || message.back() == ' ')) message.pop_back();
  LogFields fields = {{"message", message}};
  if (message.find("open files") != std::string::npos ||
      message.find("descriptor") != std::string::npos)
    fields.push_back({"hint",
                      "the process is at its open-file limit (ulimit -n); connections "
                      "are refused until some close"});
  LogEvent("http_listener", fields);
}

int PortOf(int fd) {
  sockaddr_storage address{};
  socklen_t length = sizeof(address);
  if (getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) != 0) return 0;
  if (address.ss_family == AF_INET)
    return ntohs(reinterpret_cast<sockaddr_in*>(&address)->sin_port);
  return ntohs(reinterpret_cast<sockaddr_in6*>(&address)->sin6_port);
}

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// libmicrohttpd's request callback: called once per request with its
// headers (and again for each piece of a body, which is not read).
MHD_Result HandleRequest(void* self, MHD_Connection* connection, const char* url,
                         const char* method, const char* version, const char* /*upload_data*/,
                         size_t* upload_data_size, void** /*request_state*/) {
  const HttpEndpoint* endpoint = static_cast<const HttpEndpoint*>(self);
  // A body (a POST's) is not read: its answer is 405 and the connection closes.
  if (*upload_data_size != 0) {
    *upload_data_size = 0;
    return MHD_YES;
  }
  const std::string http_version = version != nullptr ? version : "";
  if (http_version != "HTTP/1.1" && http_version != "HTTP/1.0")
    return Queue(connection, Refusal(400,
                                     "bad request: the request line is not "
                                     "'METHOD PATH HTTP/1.x'"));
  if (MHD_lookup_connection_value(connection, MHD_HEADER_KIND, "Upgrade") != nullptr)
    return Queue(connection, Refusal(400,
                                     "bad request: this port serves plain HTTP (GET "
                                     "/metrics, the fleet page); no WebSocket or other "
                                     "protocol upgrade"));
  if (const char* host = MHD_lookup_connection_value(connection, MHD_HEADER_KIND, "Host");
      host != nullptr && !endpoint->HostAllowed(host))
    return Queue(connection, Refusal(421, "misdirected request: Host '" + CappedText(host, 128) +
                                              "' is not this server's name (add it to "
                                              "metrics_hosts)"));
  HttpRequest request;
  request.method = method != nullptr ? method : "";
  std::string raw = url != nullptr ? url : "";
  // libmicrohttpd has split the query off into arguments: joined again.
  MHD_get_connection_values(
      connection, MHD_GET_ARGUMENT_KIND,
      [](void* query, MHD_ValueKind, const char* key, const char* value) {
        std::string& q = *static_cast<std::string*>(query);
        if (!q.empty()) q += '&';
        q += key;
        if (value != nullptr) q += std::string("=") + value;
        return MHD_YES;
      },
      &request.query);
  if (!DecodePath(raw, &request.path) || request.path.empty() || request.path[0] != '/')
    return Queue(connection, Refusal(400,
                                     "bad request: the path is malformed or holds a "
                                     "control character"));
  HttpResponse response;
  try {
    response = endpoint->Answer(request);
  } catch (...) {  // a page must not take the listener down
    response = HttpResponse{500, "text/plain; charset=utf-8", "internal error\n"};
  }
  return Queue(connection, response);
}

}  // namespace

StatusOr<std::unique_ptr<HttpEndpoint>> HttpEndpoint::Start(const std::string& address,
                                                            const HttpEndpointOptions& options) {
  StatusOr<int> fd = BindListeningSocket(address, "metrics (--metrics)", "--metrics");
  if (!fd.ok()) return fd.status();
  std::unique_ptr<HttpEndpoint> endpoint(new HttpEndpoint());
  for (const std::string& host : options.allowed_hosts)
    endpoint->allowed_hosts_.push_back(Lower(host));
  endpoint->port_ = PortOf(*fd);
  // An event loop (epoll) on a few threads: a connection that sends nothing,
  // drips its header or never reads its answer holds a socket and a little
  // memory, not a thread, so scrapes are answered whatever other clients do.
  // Idle connections are closed after the timeout; at most
  // kMaxConnections are open at once (more are refused and logged).
  const unsigned threads = static_cast<unsigned>(options.threads < 1 ? 1 : options.threads);
  const unsigned timeout_s =
      static_cast<unsigned>(std::max(1, (options.request_timeout_ms + 999) / 1000));
  endpoint->daemon_ = MHD_start_daemon(
      MHD_USE_INTERNAL_POLLING_THREAD | MHD_USE_EPOLL | MHD_USE_ERROR_LOG, 0, nullptr, nullptr,
      &HandleRequest, endpoint.get(), MHD_OPTION_EXTERNAL_LOGGER, &LogLibraryMessage, nullptr,
      MHD_OPTION_LISTEN_SOCKET, *fd, MHD_OPTION_THREAD_POOL_SIZE, threads,
      MHD_OPTION_CONNECTION_TIMEOUT, timeout_s, MHD_OPTION_CONNECTION_LIMIT,
      static_cast<unsigned>(options.max_connections), MHD_OPTION_UNESCAPE_CALLBACK, &KeepEscapes,
      nullptr, MHD_OPTION_END);
  if (endpoint->daemon_ == nullptr) {
    close(*fd);
    return Status::FailedPrecondition("metrics (--metrics): cannot serve HTTP on " + address);
  }
  return endpoint;
}

HttpEndpoint::~HttpEndpoint() {
  if (daemon_ != nullptr) {
    const int fd = MHD_quiesce_daemon(daemon_);
    MHD_stop_daemon(daemon_);
    if (fd >= 0) close(fd);
  }
}

void HttpEndpoint::AddPage(const std::string& path, Page page) {
  std::lock_guard<std::mutex> lock(mutex_);
  pages_[path] = std::move(page);
}

bool HttpEndpoint::HostAllowed(const std::string& header) const {
  std::string host = Lower(header);
  if (!host.empty() && host.front() == '[') {  // [v6] or [v6]:port
    const size_t close_at = host.find(']');
    if (close_at == std::string::npos) return false;
    const std::string rest = host.substr(close_at + 1);
    if (!rest.empty() &&
        (rest[0] != ':' || rest.find_first_not_of("0123456789", 1) != std::string::npos))
      return false;
    in6_addr v6;
    return inet_pton(AF_INET6, host.substr(1, close_at - 1).c_str(), &v6) == 1;
  }
  if (const size_t colon = host.rfind(':'); colon != std::string::npos) {
    if (host.find_first_not_of("0123456789", colon + 1) != std::string::npos) return false;
    host = host.substr(0, colon);
  }
  if (!host.empty() && host.back() == '.') host.pop_back();  // "localhost." is localhost
  in_addr v4;
  if (inet_pton(AF_INET, host.c_str(), &v4) == 1) return true;
  if (host == "localhost") return true;
  for (const std::string& allowed : allowed_hosts_)
    if (host == allowed) return true;
  return false;
}

HttpResponse HttpEndpoint::Answer(const HttpRequest& request) const {
  Page page;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = pages_.find(request.path);
    if (it != pages_.end()) page = it->second;
  }
  HttpResponse response;
  if (!page) {
    response.status = 404;
    response.body = "not found; try /metrics\n";
    return response;
  }
  if (request.method != "GET" && request.method != "HEAD") {
    response.status = 405;
    response.body = "only GET and HEAD\n";
    return response;
  }
  return page(request);
}

}  // namespace palletdock::server
