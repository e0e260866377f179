// Reading a server's /metrics: the HTTP fetch and the sample sums that
// palletctl bench and the server tests rely on.
#include "client/lib/metrics_scrape.h"

#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <string>
#include <thread>

namespace palletdock::client {
namespace {

constexpr char kText[] = R"(# HELP palletdock_requests_total Calls finished.
# TYPE palletdock_requests_total counter
palletdock_requests_total{code="OK",rpc="Localize"} 12
palletdock_requests_total{code="INVALID_ARGUMENT",rpc="Localize"} 3
palletdock_requests_total{code="OK",rpc="PlanPath"} 5
palletdock_requests_total_extra{rpc="Localize"} 1000
process_cpu_seconds_total 4.25
)";

TEST(MetricSumTest, SumsTheSamplesWhoseLabelsMatch) {
  EXPECT_EQ(MetricSum(kText, "palletdock_requests_total"), 20.0);
  EXPECT_EQ(MetricSum(kText, "palletdock_requests_total", {"rpc=\"Localize\""}), 15.0);
  EXPECT_EQ(MetricSum(kText, "palletdock_requests_total", {"rpc=\"Localize\"", "code=\"OK\""}),
            12.0);
  EXPECT_EQ(MetricSum(kText, "process_cpu_seconds_total"), 4.25);
}

TEST(MetricSumTest, ANameIsMatchedWholeAndCommentsAreSkipped) {
  // Neither the longer name's samples nor the HELP/TYPE lines count.
  EXPECT_EQ(MetricSum(kText, "palletdock_requests"), 0.0);
  EXPECT_EQ(MetricSum(kText, "palletdock_requests_total_extra"), 1000.0);
  EXPECT_EQ(MetricSum(kText, "no_such_metric"), 0.0);
}

// A one-shot HTTP server on a free loopback port answering `response`.
class OneShotHttpServer {
 public:
  explicit OneShotHttpServer(std::string response) {
    fd_ = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    bind(fd_, reinterpret_cast<sockaddr*>(&address), sizeof(address));
    socklen_t size = sizeof(address);
    getsockname(fd_, reinterpret_cast<sockaddr*>(&address), &size);
    port_ = ntohs(address.sin_port);
    listen(fd_, 1);
    thread_ = std::thread([this, response = std::move(response)] {
      const int connection = accept(fd_, nullptr, nullptr);
      if (connection < 0) return;
      char buffer[4096];
      std::string request;
      while (request.find("\r\n\r\n") == std::string::npos) {
        const ssize_t n = read(connection, buffer, sizeof(buffer));
        if (n <= 0) break;
        request.append(buffer, n);
      }
      request_ = request;
      (void)!write(connection, response.data(), response.size());
      close(connection);
    });
  }
  ~OneShotHttpServer() {
    thread_.join();
    close(fd_);
  }
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  const std::string& request() const { return request_; }

 private:
  int fd_ = -1;
  int port_ = 0;
  std::thread thread_;
  std::string request_;
};

// A loopback port that nothing listens on (bound, then released).
int ClosedPort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address));
  socklen_t size = sizeof(address);
  getsockname(fd, reinterpret_cast<sockaddr*>(&address), &size);
  close(fd);
  return ntohs(address.sin_port);
}

TEST(ScrapeMetricsTest, ReturnsTheBodyOfTheAnswer) {
  OneShotHttpServer server(std::string("HTTP/1.1 200 OK\r\nContent-Type: text/plain\r\n\r\n") +
                           kText);
  std::string text, error;
  ASSERT_TRUE(ScrapeMetrics(server.address(), &text, &error)) << error;
  EXPECT_EQ(text, kText);
}

TEST(ScrapeMetricsTest, ErrorsNameTheAddressAndWhatFailed) {
  std::string text, error;
  EXPECT_FALSE(ScrapeMetrics("no-port", &text, &error));
  EXPECT_NE(error.find("no-port"), std::string::npos) << error;
  EXPECT_NE(error.find("HOST:PORT"), std::string::npos) << error;

  {
    OneShotHttpServer server("HTTP/1.1 404 Not Found\r\n\r\nnothing here");
    EXPECT_FALSE(ScrapeMetrics(server.address(), &text, &error));
    EXPECT_NE(error.find("404"), std::string::npos) << error;
    EXPECT_NE(error.find(server.address()), std::string::npos) << error;
    EXPECT_NE(server.request().find("GET /metrics HTTP/1.0"), std::string::npos);
  }
  const std::string closed = "127.0.0.1:" + std::to_string(ClosedPort());
  EXPECT_FALSE(ScrapeMetrics(closed, &text, &error));
  EXPECT_NE(error.find("cannot connect to " + closed), std::string::npos) << error;
}

}  // namespace
}  // namespace palletdock::client
