#ifndef PALLETDOCK_SERVER_RATE_LIMITER_H_
#define PALLETDOCK_SERVER_RATE_LIMITER_H_

#include <cstddef>
#include <functional>
#include <mutex>
#include <string>
#include <unordered_map>

namespace palletdock::server {

// A token bucket: holds up to `burst` tokens, refills at `rate` tokens per
// second, and each admitted event takes one. Times are seconds on any
// monotonic clock the caller chooses (tests pass their own).
class TokenBucket {
 public:
  // Starts full at time `now`.
  TokenBucket(double rate, double burst, double now);

  // Takes a token if there is one at time `now`.
  bool TryTake(double now);

  // Whether the bucket would be full at `now`: it then holds no memory of
  // past events and may be forgotten (a new bucket is the same).
  bool FullAt(double now) const;

 private:
  void Refill(double now);

  double rate_;
  double burst_;
  double tokens_;
  double last_;
};

// How fast one truck may go; rate <= 0 means no limit.
struct RateLimit {
  double per_second = 0.0;
  double burst = 0.0;

  bool enabled() const { return per_second > 0.0; }
  // "10/s, burst 20"
  std::string Describe() const;
};

// One token bucket per truck id, for every thread of the server. Trucks
// whose bucket has refilled are dropped (see TokenBucket::FullAt), so the
// table holds only the trucks active within the last burst / rate seconds
// and does not grow with every truck id ever seen.
class TruckRateLimiter {
 public:
  using Clock = std::function<double()>;

  // `clock` gives monotonic seconds; the default is std::chrono::steady_clock.
  explicit TruckRateLimiter(RateLimit limit, Clock clock = nullptr);

  // Takes a token from `truck`'s bucket; false when it is empty. Always true
  // when the limit is disabled.
  bool Admit(const std::string& truck);

  const RateLimit& limit() const { return limit_; }
  // Trucks in the table now (for tests of the expiry).
  size_t tracked() const;

 private:
  // Drops the full buckets; called under the lock at most once per refill
  // time, so the cost per call stays constant on average.
  void ExpireIdle(double now);

  const RateLimit limit_;
  const Clock clock_;
  mutable std::mutex mutex_;
  std::unordered_map<std::string, TokenBucket> buckets_;
  double next_sweep_ = 0.0;
};

// The server's two per-truck limits (see RateLimitOptions).
struct TruckLimits {
  TruckLimits(RateLimit requests_limit, RateLimit stream_messages_limit,
              TruckRateLimiter::Clock clock = nullptr)
      : requests(requests_limit, clock), stream_messages(stream_messages_limit, clock) {}

  TruckRateLimiter requests;
  TruckRateLimiter stream_messages;
};

// RESOURCE_EXHAUSTED-worthy text: "truck 'T' is over its rate limit
// rate_limits.requests (20/s, burst 40); retry later".
std::string RateLimitMessage(const std::string& truck, const std::string& key,
                             const RateLimit& limit);

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_RATE_LIMITER_H_
