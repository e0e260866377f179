#include "tests/server/server_process.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>

namespace palletdock::testing {

ServerProcess::~ServerProcess() {
  if (pid_ > 0) Stop(SIGKILL, 5.0);
  if (!log_path_.empty()) std::remove(log_path_.c_str());
}

bool ServerProcess::Start(const std::vector<std::string>& args, std::string* error) {
  int out[2];
  if (pipe(out) != 0) {
    *error = "pipe failed";
    return false;
  }
  char log_template[] = "/tmp/palletdockd_log_XXXXXX";
  const int log_fd = mkstemp(log_template);
  log_path_ = log_template;
  std::vector<std::string> argv = {binary_.empty() ? PALLETDOCKD_PATH : binary_, "--listen",
                                   "127.0.0.1:0", "--metrics", "127.0.0.1:0"};
  argv.insert(argv.end(), args.begin(), args.end());
  pid_ = fork();
  if (pid_ == 0) {
    dup2(out[1], STDOUT_FILENO);
    dup2(log_fd, STDERR_FILENO);
    close(out[0]);
    std::vector<char*> c_argv;
    for (std::string& a : argv) c_argv.push_back(a.data());
    c_argv.push_back(nullptr);
    execv(c_argv[0], c_argv.data());
    _exit(127);
  }
  close(out[1]);
  close(log_fd);
  std::string line;
  char c;
  while (read(out[0], &c, 1) == 1 && c != '\n') line += c;
  close(out[0]);
  // "palletdockd listening on 127.0.0.1:PORT, metrics on port M (/metrics)"
  const std::string marker = "listening on ";
  const size_t at = line.find(marker);
  if (at == std::string::npos) {
    *error = "no address printed; log: " + Log();
    return false;
  }
  const size_t end = line.find(',', at);
  address_ = line.substr(at + marker.size(), end - at - marker.size());
  const size_t port_at = line.find("metrics on port ");
  if (port_at != std::string::npos) metrics_port_ = std::atoi(line.c_str() + port_at + 16);
  return true;
}

void ServerProcess::Signal(int signal) const {
  if (pid_ > 0) kill(pid_, signal);
}

int ServerProcess::Wait(double timeout_seconds) {
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::milliseconds(static_cast<int>(timeout_seconds * 1000));
  int status = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  kill(pid_, SIGKILL);
  waitpid(pid_, &status, 0);
  pid_ = -1;
  return -1;
}

int ServerProcess::Stop(int signal, double timeout_seconds) {
  if (pid_ <= 0) return -1;
  Signal(signal);
  return Wait(timeout_seconds);
}

std::string ServerProcess::Log() const {
  std::ifstream in(log_path_);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string MetricsText(int port) {
  std::string text, error;
  return client::ScrapeMetrics("127.0.0.1:" + std::to_string(port), &text, &error) ? text : "";
}

int RunCommand(const std::string& command, std::string* out) {
  std::FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return -1;
  char buffer[4096];
  out->clear();
  for (size_t n; (n = std::fread(buffer, 1, sizeof(buffer), pipe)) > 0;) out->append(buffer, n);
  const int status = pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace palletdock::testing
