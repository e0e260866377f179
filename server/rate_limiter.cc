#include "server/rate_limiter.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iterator>

namespace palletdock::server {
namespace {

double SteadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string Number(double v) {
  char text[32];
  std::snprintf(text, sizeof(text), "%g", v);
  return text;
}

}  // namespace

TokenBucket::TokenBucket(double rate, double burst, double now)
    : rate_(rate), burst_(burst), tokens_(burst), last_(now) {}

void TokenBucket::Refill(double now) {
  // A clock that steps back (it should not) must not drain the bucket.
  if (now > last_) {
    tokens_ = std::min(burst_, tokens_ + (now - last_) * rate_);
    last_ = now;
  }
}

bool TokenBucket::TryTake(double now) {
  Refill(now);
  if (tokens_ < 1.0) return false;
  tokens_ -= 1.0;
  return true;
}

bool TokenBucket::FullAt(double now) const {
  const double elapsed = std::max(0.0, now - last_);
  return tokens_ + elapsed * rate_ >= burst_;
}

std::string RateLimit::Describe() const {
  return Number(per_second) + "/s, burst " + Number(burst);
}

std::string RateLimitMessage(const std::string& truck, const std::string& key,
                             const RateLimit& limit) {
  return "truck '" + truck + "' is over its rate limit " + key + " (" + limit.Describe() +
         "); retry later";
}

TruckRateLimiter::TruckRateLimiter(RateLimit limit, Clock clock)
    : limit_(limit), clock_(clock ? std::move(clock) : Clock(SteadySeconds)) {}

bool TruckRateLimiter::Admit(const std::string& truck) {
  if (!limit_.enabled()) return true;
  const double now = clock_();
  std::lock_guard<std::mutex> lock(mutex_);
  if (now >= next_sweep_) ExpireIdle(now);
  auto it = buckets_.find(truck);
  if (it == buckets_.end())
    it = buckets_.emplace(truck, TokenBucket(limit_.per_second, limit_.burst, now)).first;
  return it->second.TryTake(now);
}

void TruckRateLimiter::ExpireIdle(double now) {
  for (auto it = buckets_.begin(); it != buckets_.end();)
    it = it->second.FullAt(now) ? buckets_.erase(it) : std::next(it);
  // Any bucket now in the table is full again within burst / rate seconds.
  next_sweep_ = now + limit_.burst / limit_.per_second;
}

size_t TruckRateLimiter::tracked() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return buckets_.size();
}

}  // namespace palletdock::server
