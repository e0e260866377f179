#ifndef PALLETDOCK_TESTS_SERVER_SERVER_PROCESS_H_
#define PALLETDOCK_TESTS_SERVER_SERVER_PROCESS_H_

#include <sys/types.h>

#include <string>
#include <vector>

#include "client/lib/metrics_scrape.h"

namespace palletdock::testing {

// palletdockd started the way a user starts it: the built binary, on free
// ports (port 0), its address read from the line it prints.
class ServerProcess {
 public:
  ~ServerProcess();

  // Starts PALLETDOCKD_PATH with `--listen 127.0.0.1:0 --metrics 127.0.0.1:0`
  // plus `args`; false (and `error`) when it does not come up.
  bool Start(const std::vector<std::string>& args, std::string* error);

  // Sends `signal` and waits up to `timeout_seconds` for the exit; returns
  // the exit status, or -1 if it had to be killed.
  int Stop(int signal, double timeout_seconds);

  // Sends a signal without waiting.
  void Signal(int signal) const;
  // Waits for the exit (see Stop).
  int Wait(double timeout_seconds);

  const std::string& address() const { return address_; }
  // The process id while it runs, else -1.
  pid_t pid() const { return pid_; }
  int metrics_port() const { return metrics_port_; }
  // Everything the server logged so far.
  std::string Log() const;
  // Another palletdockd binary than the built one (before Start).
  void set_binary(const std::string& path) { binary_ = path; }

 private:
  std::string binary_;
  pid_t pid_ = -1;
  std::string address_;
  int metrics_port_ = 0;
  std::string log_path_;
};

// The /metrics text of a server on 127.0.0.1:port, or "" on failure.
std::string MetricsText(int port);

// Sums samples of Prometheus text (the client library's, which palletctl
// bench uses too).
using client::MetricSum;

// Runs a command line through the shell; its exit status and stdout.
int RunCommand(const std::string& command, std::string* out);

}  // namespace palletdock::testing

#endif  // PALLETDOCK_TESTS_SERVER_SERVER_PROCESS_H_
