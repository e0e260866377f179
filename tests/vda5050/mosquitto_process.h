#ifndef PALLETDOCK_TESTS_VDA5050_MOSQUITTO_PROCESS_H_
#define PALLETDOCK_TESTS_VDA5050_MOSQUITTO_PROCESS_H_

#include <sys/types.h>

#include <string>

namespace palletdock::testing {

// A real MQTT broker (Debian's mosquitto) on a free loopback port, started
// and stopped by a test; Restart brings it back on the same port, as a
// fleet's broker comes back after maintenance.
class MosquittoProcess {
 public:
  ~MosquittoProcess();

  // Picks a free port and starts the broker; false (and `error`) when it
  // does not come up within a few seconds. With a user, the broker admits
  // only that user with that password (a mosquitto_passwd file).
  bool Start(std::string* error);
  bool StartWithPassword(const std::string& user, const std::string& password, std::string* error);
  // Stops it (SIGTERM, then SIGKILL), waiting for the exit.
  void Stop();
  // A plaintext listener (port()) and a TLS one (tls_port()) requiring a
  // client certificate signed by `ca_file`, the broker's own being
  // `cert_file` and `key_file` (PEM files).
  bool StartWithTls(const std::string& ca_file, const std::string& cert_file,
                    const std::string& key_file, std::string* error);
  int tls_port() const { return tls_port_; }

  // Start again on the same port.
  bool Restart(std::string* error);

  int port() const { return port_; }
  std::string uri() const { return "tcp://127.0.0.1:" + std::to_string(port_); }

 private:
  bool Launch(std::string* error);

  pid_t pid_ = -1;
  int port_ = 0;
  std::string dir_;
  bool password_file_ = false;
  int tls_port_ = 0;
  std::string tls_listener_;  // its configuration lines
};

}  // namespace palletdock::testing

#endif  // PALLETDOCK_TESTS_VDA5050_MOSQUITTO_PROCESS_H_
