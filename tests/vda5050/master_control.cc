#include "tests/vda5050/master_control.h"

#include <mqtt/async_client.h>

#include <chrono>

namespace palletdock::testing {

MasterControl::MasterControl() = default;

MasterControl::~MasterControl() {
  if (client_) {
    try {
      if (client_->is_connected()) client_->disconnect()->wait_for(std::chrono::seconds(2));
    } catch (const std::exception&) {
    }
  }
}

bool MasterControl::Connect(const std::string& uri, const std::string& prefix, std::string* error,
                            const std::string& user, const std::string& password) {
  prefix_ = prefix;
  client_ = std::make_unique<mqtt::async_client>(uri, "master-control-" + prefix,
                                                 static_cast<mqtt::iclient_persistence*>(nullptr));
  client_->set_connected_handler([this](const std::string&) {
    try {
      client_->subscribe(prefix_ + "/#", 1);
    } catch (const std::exception&) {
    }
  });
  client_->set_message_callback([this](mqtt::const_message_ptr m) {
    const std::string topic = m->get_topic();
    Message message{topic.substr(topic.rfind('/') + 1), m->get_payload_str(), m->is_retained()};
    std::lock_guard<std::mutex> lock(mutex_);
    messages_.push_back(std::move(message));
    arrived_.notify_all();
  });
  mqtt::connect_options options;
  options.set_clean_session(true);
  options.set_keep_alive_interval(5);
  options.set_automatic_reconnect(1, 2);
  if (!user.empty()) {
    options.set_user_name(user);
    options.set_password(password);
  }
  try {
    client_->connect(options)->wait_for(std::chrono::seconds(5));
  } catch (const std::exception& e) {
    *error = std::string("master control: ") + e.what();
    return false;
  }
  for (int k = 0; k < 50 && !client_->is_connected(); ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  if (!client_->is_connected()) {
    *error = "master control: not connected";
    return false;
  }
  return true;
}

bool MasterControl::Send(const std::string& leaf, const std::string& json) {
  try {
    client_->publish(prefix_ + "/" + leaf, json.data(), json.size(), 1, false)
        ->wait_for(std::chrono::seconds(5));
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

std::vector<MasterControl::Message> MasterControl::Messages() {
  std::lock_guard<std::mutex> lock(mutex_);
  return messages_;
}

int MasterControl::WaitFor(const std::string& leaf,
                           const std::function<bool(const std::string&)>& accept, double seconds,
                           std::size_t from) {
  const auto deadline =
      std::chrono::steady_clock::now() +
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(seconds));
  std::unique_lock<std::mutex> lock(mutex_);
  std::size_t next = from;
  while (true) {
    for (; next < messages_.size(); ++next) {
      if (messages_[next].leaf != leaf) continue;
      const std::string payload = messages_[next].payload;
      if (accept(payload)) return static_cast<int>(next);
    }
    if (arrived_.wait_until(lock, deadline) == std::cv_status::timeout &&
        std::chrono::steady_clock::now() >= deadline)
      return -1;
  }
}

}  // namespace palletdock::testing
