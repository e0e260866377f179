#include "server/session_registry.h"

#include <algorithm>
#include <cstdio>
#include <random>

#include "server/log.h"

namespace palletdock::server {
namespace {

std::int64_t NowNanos() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// A resume that finds the old stream still attached waits this long for it
// to notice its cancellation and let go.
constexpr auto kTakeoverWait = std::chrono::seconds(5);

}  // namespace

void DockSessionSlot::Touch() { last_progress = NowNanos(); }

std::string NewSessionToken() {
  std::random_device device;
  char text[33];
  std::snprintf(text, sizeof(text), "%08x%08x%08x%08x", device(), device(), device(), device());
  return text;
}

SessionRegistry::SessionRegistry(int max_sessions, double resume_grace_seconds,
                                 double idle_timeout_seconds, MetricsSink* metrics,
                                 int max_takeover_waits)
    : max_sessions_(max_sessions),
      max_takeover_waits_(max_takeover_waits),
      resume_grace_(resume_grace_seconds),
      idle_timeout_(idle_timeout_seconds),
      metrics_(metrics),
      watchdog_([this] { Watch(); }) {}

SessionRegistry::~SessionRegistry() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  changed_.notify_all();
  watchdog_.join();
}

SessionRegistry::Outcome SessionRegistry::Register(std::shared_ptr<DockSessionSlot> slot,
                                                   grpc::ServerContext* context,
                                                   const std::string& replaces_token,
                                                   bool truck_verified, int max_per_connection) {
  std::lock_guard<std::mutex> lock(mutex_);
  const std::string peer = context != nullptr ? context->peer() : "";
  auto it = entries_.find(slot->truck_id);
  if (it != entries_.end()) {
    if (it->second.context != nullptr) return Outcome::kDuplicate;
    const bool owner =
        truck_verified || (!replaces_token.empty() && replaces_token == it->second.slot->token);
    if (!owner) return Outcome::kParked;
    Erase(it, SessionDrop::kReplaced);
  }
  if (static_cast<int>(entries_.size()) >= max_sessions_) return Outcome::kFull;
  if (max_per_connection > 0 && !peer.empty()) {
    int on_connection = 0;
    for (const auto& [truck, entry] : entries_) on_connection += entry.peer == peer ? 1 : 0;
    if (on_connection >= max_per_connection) return Outcome::kConnectionFull;
  }
  slot->Touch();
  const std::string truck = slot->truck_id;
  entries_[truck] = Entry{std::move(slot), context, peer, {}};
  metrics_->AddToGauge("palletdock_trucks_active", {}, 1.0);
  return Outcome::kRegistered;
}

SessionRegistry::ResumeOutcome SessionRegistry::Resume(const std::string& truck_id,
                                                       const std::string& token,
                                                       grpc::ServerContext* context,
                                                       std::shared_ptr<DockSessionSlot>* slot) {
  std::unique_lock<std::mutex> lock(mutex_);
  auto known = [&] {
    auto it = entries_.find(truck_id);
    return it != entries_.end() && it->second.slot->token == token;
  };
  if (!known()) return ResumeOutcome::kUnknown;
  if (entries_[truck_id].context != nullptr) {
    // The truck knows the token, so this is its own reconnect racing the
    // server's notice of the break: end the old stream.
    entries_[truck_id].context->TryCancel();
    if (takeover_waits_ >= max_takeover_waits_) return ResumeOutcome::kBusy;
    ++takeover_waits_;
    const bool released = changed_.wait_for(
        lock, kTakeoverWait, [&] { return !known() || entries_[truck_id].context == nullptr; });
    --takeover_waits_;
    if (!released) return ResumeOutcome::kBusy;
    if (!known()) return ResumeOutcome::kUnknown;
  }
  Entry& entry = entries_[truck_id];
  entry.context = context;
  entry.peer = context != nullptr ? context->peer() : "";
  entry.slot->idle_expired = false;
  entry.slot->Touch();
  *slot = entry.slot;
  return ResumeOutcome::kResumed;
}

void SessionRegistry::Detach(const DockSessionSlot& slot, bool park) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = entries_.find(slot.truck_id);
    if (it == entries_.end() || it->second.slot.get() != &slot) return;
    if (park) {
      it->second.context = nullptr;
      it->second.parked_at = std::chrono::steady_clock::now();
      if (it->second.slot->trace) it->second.slot->trace->Parked();
      LogEvent("dock_parked",
               {{"truck", slot.truck_id}, {"grace_s", std::to_string(resume_grace_.count())}});
    } else {
      Erase(it, SessionDrop::kClosed);
    }
  }
  changed_.notify_all();
}

void SessionRegistry::Erase(std::map<std::string, Entry>::iterator it, SessionDrop why) {
  *it->second.slot->ended = true;
  if (const char* text = SessionDropText(why); text[0] != '\0')
    LogEvent("dock_dropped", {{"truck", it->first}, {"reason", text}});
  if (const std::shared_ptr<SessionTrace>& trace = it->second.slot->trace) {
    trace->Ended(why);
    ended_.push_front(trace);
    if (ended_.size() > kEndedKept) ended_.pop_back();
  }
  entries_.erase(it);
  metrics_->AddToGauge("palletdock_trucks_active", {}, -1.0);
}

void SessionRegistry::EndAll() {
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto& [truck, entry] : entries_) *entry.slot->ended = true;
}

void SessionRegistry::Opening(grpc::ServerContext* context) {
  std::lock_guard<std::mutex> lock(mutex_);
  openings_[context] = std::chrono::steady_clock::now();
}

void SessionRegistry::Opened(grpc::ServerContext* context) {
  std::lock_guard<std::mutex> lock(mutex_);
  openings_.erase(context);
}

int SessionRegistry::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return static_cast<int>(entries_.size());
}

std::vector<std::shared_ptr<const SessionTrace>> SessionRegistry::Traces() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<std::shared_ptr<const SessionTrace>> traces;
  for (const auto& [truck, entry] : entries_)
    if (entry.slot->trace) traces.push_back(entry.slot->trace);
  for (const std::shared_ptr<const SessionTrace>& trace : ended_) {
    const bool shown = std::any_of(traces.begin(), traces.end(), [&](const auto& t) {
      return t->truck_id() == trace->truck_id();
    });
    if (!shown) traces.push_back(trace);
  }
  return traces;
}

void SessionRegistry::Watch() {
  // Checks a few times per idle timeout, so a stalled stream goes within
  // about 1.25 timeouts.
  const auto period = std::chrono::duration_cast<std::chrono::milliseconds>(std::clamp(
      idle_timeout_ / 4, std::chrono::duration<double>(0.01), std::chrono::duration<double>(0.5)));
  std::unique_lock<std::mutex> lock(mutex_);
  while (!changed_.wait_for(lock, period, [this] { return stopping_; })) {
    const auto now = std::chrono::steady_clock::now();
    const std::int64_t now_ns = NowNanos();
    const auto idle_ns =
        std::chrono::duration_cast<std::chrono::nanoseconds>(idle_timeout_).count();
    for (auto it = openings_.begin(); it != openings_.end();) {
      if (now - it->second > idle_timeout_) {
        it->first->TryCancel();
        it = openings_.erase(it);
      } else {
        ++it;
      }
    }
    for (auto it = entries_.begin(); it != entries_.end();) {
      Entry& entry = it->second;
      if (entry.context == nullptr) {
        if (now - entry.parked_at > resume_grace_) {
          Erase(it++, SessionDrop::kNotResumed);
          continue;
        }
      } else if (!entry.slot->idle_expired && now_ns - entry.slot->last_progress > idle_ns) {
        entry.slot->idle_expired = true;
        entry.context->TryCancel();
      }
      ++it;
    }
  }
}

}  // namespace palletdock::server
