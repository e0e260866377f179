#ifndef PALLETDOCK_CLIENT_PALLETCTL_NETWORK_EMULATION_H_
#define PALLETDOCK_CLIENT_PALLETCTL_NETWORK_EMULATION_H_

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <utility>

#include "core/common/random.h"

namespace palletdock::palletctl {

// A network between a simulated truck and the server, for tests: every
// message is delayed (latency plus uniform jitter, one way) and a message
// that may be lost is lost with probability `loss`. A gRPC stream delivers
// in order, so jitter never reorders: a message is delivered no earlier than
// the one before it. Times are the truck's clock, so an accelerated run
// sees the same delays as a paced one.
struct NetworkEmulationOptions {
  double latency = 0.0;  // s, one way
  double jitter = 0.0;   // s, each delay uniform in latency +- jitter
  double loss = 0.0;     // probability a droppable message is lost

  bool active() const { return latency > 0.0 || jitter > 0.0 || loss > 0.0; }
  bool IsValid(std::string* error) const {
    auto fail = [&](const char* message) {
      if (error != nullptr) *error = message;
      return false;
    };
    if (!(std::isfinite(latency) && latency >= 0.0 && latency <= 10.0))
      return fail("latency: must be in [0, 10] s");
    if (!(std::isfinite(jitter) && jitter >= 0.0 && jitter <= latency))
      return fail("jitter: must be in [0, latency]");
    if (!(loss >= 0.0 && loss < 1.0)) return fail("loss: must be in [0, 1)");
    return true;
  }
};

// One direction of the emulated network: items pushed at a time come out at
// their delivery time, in order.
template <typename T>
class DelayLine {
 public:
  DelayLine(const NetworkEmulationOptions& options, std::uint64_t seed)
      : options_(options), rng_(seed) {}

  // Sends `item` at `now`. A droppable item may be lost: false then.
  bool Push(double now, T item, bool droppable) {
    if (droppable && options_.loss > 0.0 && rng_.Bernoulli(options_.loss)) {
      ++lost_;
      return false;
    }
    const double delay = options_.latency +
                         (options_.jitter > 0.0 ? rng_.Uniform(-1.0, 1.0) * options_.jitter : 0.0);
    last_delivery_ = std::max(last_delivery_, now + std::max(0.0, delay));
    queue_.emplace_back(last_delivery_, std::move(item));
    return true;
  }
  // The next item delivered by `now`, if any, with its delivery time.
  std::optional<std::pair<double, T>> PopDue(double now) {
    if (queue_.empty() || queue_.front().first > now) return std::nullopt;
    std::optional<std::pair<double, T>> item(std::move(queue_.front()));
    queue_.pop_front();
    return item;
  }
  // When the last item pushed is delivered.
  double last_delivery() const { return last_delivery_; }
  bool empty() const { return queue_.empty(); }
  void Clear() { queue_.clear(); }
  long lost() const { return lost_; }

 private:
  NetworkEmulationOptions options_;
  Rng rng_;
  std::deque<std::pair<double, T>> queue_;
  double last_delivery_ = -1e300;
  long lost_ = 0;
};

}  // namespace palletdock::palletctl

#endif  // PALLETDOCK_CLIENT_PALLETCTL_NETWORK_EMULATION_H_
