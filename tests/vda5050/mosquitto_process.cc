#include "tests/vda5050/mosquitto_process.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <pwd.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <thread>

namespace palletdock::testing {
namespace {

int FreePort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return 0;
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  address.sin_port = 0;
  socklen_t length = sizeof(address);
  int port = 0;
  if (bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) == 0 &&
      getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) == 0)
    port = ntohs(address.sin_port);
  close(fd);
  return port;
}

bool Accepts(int port) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return false;
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  address.sin_port = htons(static_cast<uint16_t>(port));
  const bool ok = connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) == 0;
  close(fd);
  return ok;
}

std::string MosquittoBinary() {
  for (const char* path : {"/usr/sbin/mosquitto", "/usr/bin/mosquitto"})
    if (access(path, X_OK) == 0) return path;
  return "mosquitto";
}

}  // namespace

MosquittoProcess::~MosquittoProcess() { Stop(); }

bool MosquittoProcess::Start(std::string* error) {
  char pattern[] = "/tmp/palletdock-mosquitto-XXXXXX";
  if (mkdtemp(pattern) == nullptr) {
    *error = "mkdtemp failed";
    return false;
  }
  dir_ = pattern;
  // A port another test takes between FreePort and the bind makes the
  // broker exit: a few tries with new ports.
  for (int attempt = 0; attempt < 5; ++attempt) {
    port_ = FreePort();
    if (port_ != 0 && Launch(error)) return true;
  }
  return false;
}

bool MosquittoProcess::StartWithPassword(const std::string& user, const std::string& password,
                                         std::string* error) {
  char pattern[] = "/tmp/palletdock-mosquitto-XXXXXX";
  if (mkdtemp(pattern) == nullptr) {
    *error = "mkdtemp failed";
    return false;
  }
  dir_ = pattern;
  const std::string command = "mosquitto_passwd -c -b '" + dir_ + "/passwd' '" + user + "' '" +
                              password + "' >/dev/null 2>&1";
  if (std::system(command.c_str()) != 0) {
    *error = "mosquitto_passwd failed: " + command;
    return false;
  }
  password_file_ = true;
  for (int attempt = 0; attempt < 5; ++attempt) {
    port_ = FreePort();
    if (port_ != 0 && Launch(error)) return true;
  }
  return false;
}

bool MosquittoProcess::StartWithTls(const std::string& ca_file, const std::string& cert_file,
                                    const std::string& key_file, std::string* error) {
  char pattern[] = "/tmp/palletdock-mosquitto-XXXXXX";
  if (mkdtemp(pattern) == nullptr) {
    *error = "mkdtemp failed";
    return false;
  }
  dir_ = pattern;
  for (int attempt = 0; attempt < 5; ++attempt) {
    port_ = FreePort();
    tls_port_ = FreePort();
    if (port_ == 0 || tls_port_ == 0 || port_ == tls_port_) continue;
    tls_listener_ = "listener " + std::to_string(tls_port_) + " 127.0.0.1\ncafile " + ca_file +
                    "\ncertfile " + cert_file + "\nkeyfile " + key_file +
                    "\nrequire_certificate true\n";
    if (Launch(error)) return true;
  }
  return false;
}

bool MosquittoProcess::Restart(std::string* error) {
  Stop();
  // The old socket may linger a moment before the port is free again.
  for (int attempt = 0; attempt < 20; ++attempt) {
    if (Launch(error)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  return false;
}

bool MosquittoProcess::Launch(std::string* error) {
  const std::string config = dir_ + "/mosquitto.conf";
  {
    std::ofstream out(config);
    out << "listener " << port_ << " 127.0.0.1\n"
        << (password_file_ ? "allow_anonymous false\npassword_file " + dir_ + "/passwd\n"
                           : std::string("allow_anonymous true\n"))
        << tls_listener_ << "persistence false\n"
        << "log_type error\nlog_dest stderr\n";
    // Keep the test's user (a broker started as root would drop to user
    // mosquitto, which also drops the parent-death signal below).
    if (const passwd* user = getpwuid(getuid())) out << "user " << user->pw_name << "\n";
  }
  const std::string binary = MosquittoBinary();
  pid_ = fork();
  if (pid_ == 0) {
    prctl(PR_SET_PDEATHSIG, SIGTERM);  // no broker outlives a crashed test
    execl(binary.c_str(), binary.c_str(), "-c", config.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  if (pid_ < 0) {
    *error = "fork failed";
    return false;
  }
  for (int k = 0; k < 100; ++k) {
    if (Accepts(port_)) return true;
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      *error = "mosquitto (" + binary + ") exited at start on port " + std::to_string(port_);
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  *error = "mosquitto did not listen on port " + std::to_string(port_) + " within 5 s";
  Stop();
  return false;
}

void MosquittoProcess::Stop() {
  if (pid_ <= 0) return;
  kill(pid_, SIGTERM);
  for (int k = 0; k < 100; ++k) {
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  kill(pid_, SIGKILL);
  waitpid(pid_, nullptr, 0);
  pid_ = -1;
}

}  // namespace palletdock::testing
