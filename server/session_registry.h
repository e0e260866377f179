#ifndef PALLETDOCK_SERVER_SESSION_REGISTRY_H_
#define PALLETDOCK_SERVER_SESSION_REGISTRY_H_

#include <grpcpp/grpcpp.h>

#include <chrono>
#include <condition_variable>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "server/dock_session_slot.h"
#include "server/metrics_sink.h"
#include "server/session_drop.h"

namespace palletdock::server {

// The trucks' docking sessions, keyed by truck id, each attached to its
// Dock stream or parked after the stream broke. One stream per truck: a
// second start is refused rather than replacing the first, because two
// controllers steering one truck, or a stale stream silently losing control
// mid-approach, is worse than a clear refusal the truck can act on. Only a
// resume with the session's token takes over (the truck's own reconnect,
// which may come before the server has noticed the old stream break).
//
// A watchdog thread cancels attached streams idle for longer than the idle
// timeout (the stream's handler then aborts and frees the session) and drops
// parked sessions older than the resume grace.
class SessionRegistry {
 public:
  // `max_sessions` >= 1 counts attached and parked sessions; `metrics`
  // (palletdock_trucks_active) must outlive the registry. At most
  // `max_takeover_waits` resumes wait at once for an old stream to let go
  // (see Resume).
  SessionRegistry(int max_sessions, double resume_grace_seconds, double idle_timeout_seconds,
                  MetricsSink* metrics, int max_takeover_waits = 2);
  ~SessionRegistry();

  SessionRegistry(const SessionRegistry&) = delete;
  SessionRegistry& operator=(const SessionRegistry&) = delete;

  enum class Outcome { kRegistered, kDuplicate, kParked, kFull, kConnectionFull };

  // A new docking for slot->truck_id, attached to `context`. A parked
  // session of the same truck is dropped (the truck started over) only when
  // the caller proved to be that truck: `replaces_token` is the session's
  // token, or `truck_verified` (its certificate names the truck); else
  // kParked and nothing changes. `max_per_connection` > 0: kConnectionFull
  // when that many sessions (attached or parked) were opened or last
  // resumed on the caller's connection (its gRPC peer, address and port),
  // so that one anonymous client cannot take every slot.
  Outcome Register(std::shared_ptr<DockSessionSlot> slot, grpc::ServerContext* context,
                   const std::string& replaces_token = "", bool truck_verified = false,
                   int max_per_connection = 0);

  // Raises the ended flag of every session (their running localizations
  // stop): the server is stopping.
  void EndAll();

  enum class ResumeOutcome { kResumed, kUnknown, kBusy };

  // The session of `truck_id` whose token is `token`, attached to `context`.
  // If its old stream is still attached it is cancelled and, once it has
  // let go, taken over (kBusy if it does not within seconds). The wait holds
  // the calling thread, an event-loop thread, while the old stream's end
  // needs another: when `max_takeover_waits` resumes wait already, kBusy at
  // once (the old stream is cancelled all the same; the truck's retry takes
  // the session over). kUnknown: no such session (never was, expired, or
  // the server restarted).
  ResumeOutcome Resume(const std::string& truck_id, const std::string& token,
                       grpc::ServerContext* context, std::shared_ptr<DockSessionSlot>* slot);

  // The stream of `slot` ended. `park`: keep the session for the resume
  // grace period; otherwise it is over and freed.
  void Detach(const DockSessionSlot& slot, bool park);

  // A stream that has sent nothing yet is watched too, so that a client
  // that opens Dock streams and stays silent holds no thread for longer
  // than the idle timeout: call Opening before the first read and Opened
  // after it.
  void Opening(grpc::ServerContext* context);
  void Opened(grpc::ServerContext* context);

  int size() const;

  // The fleet page's view: the traces of the attached and parked sessions,
  // then of the last kEndedKept sessions that ended (newest first), each
  // truck once.
  static constexpr size_t kEndedKept = 16;
  std::vector<std::shared_ptr<const SessionTrace>> Traces() const;
  double resume_grace_seconds() const { return resume_grace_.count(); }
  double idle_timeout_seconds() const { return idle_timeout_.count(); }

 private:
  struct Entry {
    std::shared_ptr<DockSessionSlot> slot;
    grpc::ServerContext* context = nullptr;  // the attached stream; null when parked
    std::string peer;                        // the connection that opened or last resumed it
    std::chrono::steady_clock::time_point parked_at;
  };

  void Watch();
  // Removes `it`, ending its session; mutex_ held.
  void Erase(std::map<std::string, Entry>::iterator it, SessionDrop why);

  const int max_sessions_;
  const int max_takeover_waits_;
  int takeover_waits_ = 0;  // mutex_ held
  const std::chrono::duration<double> resume_grace_;
  const std::chrono::duration<double> idle_timeout_;
  MetricsSink* const metrics_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::map<std::string, Entry> entries_;
  std::map<grpc::ServerContext*, std::chrono::steady_clock::time_point> openings_;
  std::deque<std::shared_ptr<const SessionTrace>> ended_;  // newest first
  bool stopping_ = false;
  std::thread watchdog_;
};

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_SESSION_REGISTRY_H_
