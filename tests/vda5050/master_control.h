#ifndef PALLETDOCK_TESTS_VDA5050_MASTER_CONTROL_H_
#define PALLETDOCK_TESTS_VDA5050_MASTER_CONTROL_H_

#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace mqtt {
class async_client;
}

namespace palletdock::testing {

// A scripted VDA 5050 master control: a real MQTT client on the test's
// broker that sends orders and instant actions to one vehicle and keeps
// every message the vehicle publishes, in order of arrival. It reconnects
// by itself when the broker comes back.
class MasterControl {
 public:
  struct Message {
    std::string leaf;  // "state", "connection", ...
    std::string payload;
    bool retained = false;
  };

  MasterControl();
  ~MasterControl();
  // `prefix` is interface/major/manufacturer/serial (no trailing slash).
  bool Connect(const std::string& uri, const std::string& prefix, std::string* error,
               const std::string& user = "", const std::string& password = "");
  bool Send(const std::string& leaf, const std::string& json);

  std::vector<Message> Messages();
  // Waits up to `seconds` for a message on `leaf` (received after index
  // `from` of Messages()) whose payload passes `accept`; its index or -1.
  int WaitFor(const std::string& leaf, const std::function<bool(const std::string&)>& accept,
              double seconds, std::size_t from = 0);

 private:
  std::unique_ptr<mqtt::async_client> client_;
  std::string prefix_;
  std::mutex mutex_;
  std::condition_variable arrived_;
  std::vector<Message> messages_;
};

}  // namespace palletdock::testing

#endif  // PALLETDOCK_TESTS_VDA5050_MASTER_CONTROL_H_
