#include "server/http_endpoint.h"

#include <civetweb.h>

#include <cstring>
#include <utility>
#include <vector>

namespace palletdock::server {
namespace {

const char* Reason(int status) {
  switch (status) {
    case 200:
      return "OK";
    case 400:
      return "Bad Request";
    case 404:
      return "Not Found";
    case 405:
      return "Method Not Allowed";
    case 500:
      return "Internal Server Error";
    default:
      return "Unknown";
  }
}

// Every civetweb call here writes bytes, none formats: the printf-style
// paths of this civetweb build are the ones that crashed.
void Send(mg_connection* connection, const HttpResponse& response, bool head) {
  std::string header = "HTTP/1.1 " + std::to_string(response.status) + " " +
                       Reason(response.status) + "\r\nContent-Type: " + response.content_type +
                       "\r\nContent-Length: " + std::to_string(response.body.size()) +
                       "\r\nConnection: close\r\n";
  if (response.status == 405) header += "Allow: GET, HEAD\r\n";
  header += "\r\n";
  mg_write(connection, header.data(), header.size());
  if (!head && !response.body.empty())
    mg_write(connection, response.body.data(), response.body.size());
}

}  // namespace

StatusOr<std::unique_ptr<HttpEndpoint>> HttpEndpoint::Start(const std::string& address,
                                                            int threads) {
  mg_init_library(0);
  std::unique_ptr<HttpEndpoint> endpoint(new HttpEndpoint());
  const std::string thread_count = std::to_string(threads < 1 ? 1 : threads);
  // No document root: nothing on disk is served. Short timeouts, so a
  // client that opens connections and sends nothing holds a thread briefly.
  const char* options[] = {"listening_ports",
                           address.c_str(),
                           "num_threads",
                           thread_count.c_str(),
                           "request_timeout_ms",
                           "5000",
                           "enable_keep_alive",
                           "no",
                           nullptr};
  mg_callbacks callbacks;
  std::memset(&callbacks, 0, sizeof(callbacks));
  mg_init_data init;
  std::memset(&init, 0, sizeof(init));
  init.callbacks = &callbacks;
  init.configuration_options = options;
  char text[256] = {0};
  unsigned code = 0;
  mg_error_data error;
  error.code = &code;
  error.text = text;
  error.text_buffer_size = sizeof(text);
  endpoint->context_ = mg_start2(&init, &error);
  if (endpoint->context_ == nullptr)
    return Status::FailedPrecondition(
        "metrics (--metrics): cannot listen on " + address + ": " +
        (text[0] != '\0' ? std::string(text) : std::string("address in use or not available")));
  // "**" matches every URI, "/" and "/favicon.ico" as much as "/metrics".
  mg_set_request_handler(endpoint->context_, "**", &HttpEndpoint::HandleRequest, endpoint.get());
  std::vector<mg_server_port> ports(4);
  const int count =
      mg_get_server_ports(endpoint->context_, static_cast<int>(ports.size()), ports.data());
  endpoint->port_ = count > 0 ? ports[0].port : 0;
  return endpoint;
}

HttpEndpoint::~HttpEndpoint() {
  if (context_ != nullptr) mg_stop(context_);
}

void HttpEndpoint::AddPage(const std::string& path, Page page) {
  std::lock_guard<std::mutex> lock(mutex_);
  pages_[path] = std::move(page);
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

int HttpEndpoint::HandleRequest(mg_connection* connection, void* endpoint) {
  const mg_request_info* info = mg_get_request_info(connection);
  HttpRequest request;
  if (info != nullptr) {
    if (info->request_method != nullptr) request.method = info->request_method;
    if (info->local_uri != nullptr) request.path = info->local_uri;
    if (info->query_string != nullptr) request.query = info->query_string;
  }
  HttpResponse response;
  try {
    response = static_cast<const HttpEndpoint*>(endpoint)->Answer(request);
  } catch (...) {  // a page must not take the listener down
    response = HttpResponse{500, "text/plain; charset=utf-8", "internal error\n"};
  }
  Send(connection, response, request.method == "HEAD");
  return response.status;
}

}  // namespace palletdock::server
