#include "server/localize_handler.h"

#include <memory>
#include <utility>

#include "core/vision/vision_localization.h"
#include "proto/convert/diagnostics_adapter.h"
#include "proto/convert/localize_adapter.h"
#include "server/cancellation_status.h"
#include "server/localization_metrics.h"

namespace palletdock::server {

void LocalizeHandler::OnMessage(grpc::ByteBuffer* message) {
  if (message->Length() <= kLargeRequestBytes) {
    RpcHandler::OnMessage(message);
    return;
  }
  // Parse, checks and the work it asks for go to the lane whole (the work
  // then runs on that lane thread too, when the estimate says expensive).
  // When the lane's queue is full it is refused unparsed.
  auto bytes = std::make_shared<grpc::ByteBuffer>();
  bytes->Swap(message);
  if (parts().pool->TrySubmit([this, bytes] { RpcHandler::OnMessage(bytes.get()); },
                              {context()->peer(), true}))
    return;
  log().emplace_back("lane", "expensive");
  Finish(PoolBusyStatus(*parts().pool, true));
}

void LocalizeHandler::OnRequest(const v1::LocalizeCall& request) {
  // The call's one check: nothing after it checks the request again.
  StatusOr<LocalizeJob> job = PrepareLocalizeJob(request, *parts().options);
  if (!job.ok()) {
    Finish(job.status());
    return;
  }
  const double work_units = LocalizeWorkUnits(*job);
  const double threshold = parts().options->expensive_lane.work_units;
  const WorkClass work_class{context()->peer(), threshold > 0.0 && work_units > threshold};
  log().emplace_back("model", CappedText(job->model_name, 128));
  log().emplace_back("scans", std::to_string(job->request->scans.size()));
  if (work_class.expensive) log().emplace_back("lane", "expensive");
  auto shared_job = std::make_shared<LocalizeJob>(std::move(job).value());
  RunOnPoolThen<StatusOr<LocalizeResult>>(
      parts().pool, call()->cancelled(),
      [shared_job](const std::function<bool()>& abandoned) -> StatusOr<LocalizeResult> {
        // Here, on the lane the estimate chose, not on the event loop.
        if (Status s = PrepareVision(shared_job.get()); !s.ok()) return s;
        return LocalizeWithVision(shared_job->localizer, shared_job->request, *shared_job->model,
                                  shared_job->vision_filter, {},
                                  [&abandoned](long) { return abandoned(); });
      },
      [this, shared_job](PoolOutcome<StatusOr<LocalizeResult>> outcome) {
        Answer(std::move(outcome), *shared_job);
      },
      work_class);
}

void LocalizeHandler::Answer(PoolOutcome<StatusOr<LocalizeResult>> outcome,
                             const LocalizeJob& job) {
  if (!outcome.status.ok()) {
    Finish(outcome.status);
    return;
  }
  // Every search that ran is counted, a stopped one as cancelled.
  if (outcome.result)
    ReportLocalization(parts().metrics, ModelLabel(job.model_name, job.client_model),
                       *outcome.result);
  if (outcome.cancelled || !outcome.result) {
    Finish(CancellationStatus(context()->deadline()));
    return;
  }
  if (!outcome.result->ok()) {
    Finish(outcome.result->status());
    return;
  }
  const LocalizeResult& r = **outcome.result;
  log().emplace_back("outcome", r.accepted ? "accepted" : "rejected");
  if (!r.accepted) log().emplace_back("reason", r.reason);
  log().emplace_back("queue_ms", Millis(outcome.queue_seconds));
  v1::LocalizeReply reply;
  *reply.mutable_result() = ResultToProto("", r);
  reply.mutable_result()->clear_file();
  *reply.mutable_diagnostics() = DiagnosticsToProto(r.diagnostics);
  reply.mutable_diagnostics()->set_queue_seconds(outcome.queue_seconds);
  reply.mutable_diagnostics()->set_total_seconds(elapsed_seconds());
  Send(reply);
  Finish(grpc::Status::OK);
}

}  // namespace palletdock::server
