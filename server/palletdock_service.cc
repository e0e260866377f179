#include "server/palletdock_service.h"

#include <grpcpp/support/method_handler.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <utility>

#include "server/grpc_status.h"
#include "server/malformed_request.h"
#include "server/pool_call.h"
#include "server/tls_identity.h"

namespace palletdock::server {
namespace {

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

PalletdockService::PalletdockService(const ServerOptions* options, WorkPool* pool,
                                     SessionRegistry* sessions, TruckLimits* truck_limits,
                                     MetricsSink* metrics)
    : options_(options),
      pool_(pool),
      truck_limits_(truck_limits),
      metrics_(metrics),
      request_localize_(
          [this](grpc::ServerContext* context, grpc::ByteBuffer* call,
                 LocalizeCall::Responder* responder, grpc::ServerCompletionQueue* queue,
                 void* tag) { RequestLocalize(context, call, responder, queue, queue, tag); }),
      serve_localize_([this](LocalizeCall* call) { ServeLocalize(call); }),
      localize_(options, pool, metrics),
      plan_path_(options, pool, metrics),
      dock_(options, pool, sessions, truck_limits, metrics) {
  // Dock's bytes go to ServeDock unparsed (method 2 of palletdock.v1.Palletdock,
  // in the proto's order; the synchronous API has no WithRawMethod_ for it).
  constexpr int kDockMethod = 2;
  MarkMethodStreamed(
      kDockMethod, new grpc::internal::BidiStreamingHandler<PalletdockService, grpc::ByteBuffer,
                                                            grpc::ByteBuffer>(
                       [](PalletdockService* service, grpc::ServerContext* context,
                          ParsingDockStream::Raw* raw) { return service->ServeDock(context, raw); },
                       this));
}

grpc::Status PalletdockService::AdmitUnary(const std::string& rpc,
                                           const grpc::ServerContextBase& context, LogFields* log) {
  // Unary calls name no truck in their messages: only a truck certificate
  // says whose budget they take. Callers without one are bounded by the
  // work queue alone.
  if (!options_->tls.mutual()) return grpc::Status::OK;
  const PeerIdentity peer = IdentityOf(context);
  if (peer.truck_id.empty()) return grpc::Status::OK;
  log->emplace_back("truck", peer.truck_id);
  if (truck_limits_->requests.Admit(peer.truck_id)) return grpc::Status::OK;
  metrics_->Increment("palletdock_rate_limited_total", {{"rpc", rpc}, {"limit", "requests"}});
  return grpc::Status(
      grpc::StatusCode::RESOURCE_EXHAUSTED,
      RateLimitMessage(peer.truck_id, "rate_limits.requests", truck_limits_->requests.limit()));
}

bool PalletdockService::Enter() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (draining_) return false;
  ++in_flight_;
  return true;
}

void PalletdockService::Leave() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (--in_flight_ == 0) idle_.notify_all();
}

bool PalletdockService::Drain(double seconds) {
  std::unique_lock<std::mutex> lock(mutex_);
  draining_ = true;
  return idle_.wait_for(lock, std::chrono::duration<double>(seconds),
                        [this] { return in_flight_ == 0; });
}

void PalletdockService::Finish(const std::string& rpc, const std::string& peer, double seconds,
                               const grpc::Status& status, LogFields fields) const {
  const std::string code = GrpcCodeName(status.error_code());
  metrics_->Increment("palletdock_requests_total", {{"rpc", rpc}, {"code", code}});
  if (rpc != "Dock")
    metrics_->Observe("palletdock_request_duration_seconds", {{"rpc", rpc}}, seconds);
  LogFields line = {{"rpc", rpc}, {"peer", peer}, {"code", code}, {"ms", Millis(seconds)}};
  for (auto& field : fields) line.push_back(std::move(field));
  if (!status.ok()) line.emplace_back("error", status.error_message());
  LogEvent("rpc", line);
}

void PalletdockService::RequestCalls(grpc::ServerCompletionQueue* queue) {
  if (!localize_asked_.exchange(true))
    LocalizeCall::Await(request_localize_, &serve_localize_, queue, &localize_asked_);
}

void PalletdockService::RunUnary(
    const std::string& rpc, grpc::ServerContextBase* context,
    std::shared_ptr<const std::atomic<bool>> cancelled,
    const std::function<void(std::shared_ptr<const std::atomic<bool>>, UnaryDone)>& start,
    std::function<void(double seconds)> on_ok, std::function<void(const grpc::Status&)> finish) {
  const auto started = std::chrono::steady_clock::now();
  LogFields admission;
  grpc::Status refused;
  if (!Enter()) {
    refused = grpc::Status(grpc::StatusCode::UNAVAILABLE, "server is shutting down");
  } else if (refused = AdmitUnary(rpc, *context, &admission); !refused.ok()) {
    Leave();
  }
  if (!refused.ok()) {
    Finish(rpc, context->peer(), SecondsSince(started), refused, std::move(admission));
    finish(refused);
    return;
  }
  // Runs once, on this thread or a worker; the call (context, reply) lives
  // until `finish`.
  start(std::move(cancelled),
        [this, rpc, context, started, on_ok = std::move(on_ok), finish = std::move(finish),
         admission = std::move(admission)](const grpc::Status& answer, LogFields log) mutable {
          const grpc::Status status = SafeStatus(answer);
          const double seconds = SecondsSince(started);
          if (status.ok() && on_ok) on_ok(seconds);
          // Counted and logged before the answer leaves: a client that has
          // its answer finds it in /metrics (measured: answering first gains
          // nothing beyond this VM's noise).
          for (auto& field : log) admission.push_back(std::move(field));
          Finish(rpc, context->peer(), seconds, status, std::move(admission));
          Leave();
          finish(status);
        });
}

void PalletdockService::ServeLocalize(LocalizeCall* call) {
  // A large request goes to the expensive lane whole (parse, checks and
  // the work it asks for, which then runs on that lane thread too). When
  // the lane's queue is full it is refused unparsed (answered, counted and
  // logged as any call).
  if (call->request_bytes() > kLargeRequestBytes) {
    if (pool_->TrySubmit(
            [this, call] {
              call->Parse();
              ServeParsedLocalize(call);
            },
            {call->context()->peer(), true}))
      return;
    RunUnary(
        "Localize", call->context(), call->cancelled(),
        [this](std::shared_ptr<const std::atomic<bool>>, UnaryDone done) {
          done(PoolBusyStatus(*pool_, true), {{"lane", "expensive"}});
        },
        nullptr, [call](const grpc::Status& status) { call->Finish(status); });
    return;
  }
  call->Parse();
  ServeParsedLocalize(call);
}

void PalletdockService::ServeParsedLocalize(LocalizeCall* call) {
  RunUnary(
      "Localize", call->context(), call->cancelled(),
      [this, call](std::shared_ptr<const std::atomic<bool>> cancelled, UnaryDone done) {
        if (!call->parsed()) {
          done(MalformedRequest("Localize", "palletdock.v1.LocalizeCall", metrics_),
               {{"malformed", "yes"}});
          return;
        }
        localize_.Start(call->context()->peer(), call->request(), call->reply(),
                        std::move(cancelled), call->context()->deadline(), std::move(done));
      },
      [call](double seconds) { call->reply()->mutable_diagnostics()->set_total_seconds(seconds); },
      [call](const grpc::Status& status) { call->Finish(status); });
}

grpc::Status PalletdockService::PlanPath(grpc::ServerContext* context, const v1::PlanPathCall* call,
                                         v1::PlanPathReply* reply) {
  // The answer, from whichever thread knows it; shared because that thread
  // may still be leaving `finish` when this one returns.
  struct Answer {
    std::mutex mutex;
    std::condition_variable known;
    std::optional<grpc::Status> status;
  };
  auto answer = std::make_shared<Answer>();
  auto cancelled = std::make_shared<std::atomic<bool>>(false);
  RunUnary(
      "PlanPath", context, cancelled,
      [this, context, call, reply](std::shared_ptr<const std::atomic<bool>> cancelled,
                                   UnaryDone done) {
        plan_path_.Start(*call, reply, std::move(cancelled), context->deadline(), std::move(done));
      },
      nullptr,
      [answer](const grpc::Status& status) {
        std::lock_guard<std::mutex> lock(answer->mutex);
        answer->status = status;
        answer->known.notify_one();
      });
  // A synchronous call hears of its cancel only by asking: while the work
  // waits for a worker, a cancelled call is dropped within one look.
  constexpr std::chrono::milliseconds kCancelLookInterval{10};
  std::unique_lock<std::mutex> lock(answer->mutex);
  while (!answer->known.wait_for(lock, kCancelLookInterval,
                                 [&] { return answer->status.has_value(); })) {
    if (context->IsCancelled()) cancelled->store(true);
  }
  return *answer->status;
}

grpc::Status PalletdockService::ServeDock(grpc::ServerContext* context,
                                          ParsingDockStream::Raw* raw) {
  ParsingDockStream parsing(raw);
  ParsingDockStream* stream = &parsing;
  const auto start = std::chrono::steady_clock::now();
  LogFields log;
  if (!Enter()) {
    const grpc::Status refused(grpc::StatusCode::UNAVAILABLE, "server is shutting down");
    Finish("Dock", context->peer(), SecondsSince(start), refused, std::move(log));
    return refused;
  }
  const grpc::Status status = SafeStatus(dock_.Handle(context, stream, &log));
  Leave();
  Finish("Dock", context->peer(), SecondsSince(start), status, std::move(log));
  return status;
}

}  // namespace palletdock::server
