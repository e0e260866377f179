// A PlanPath call in protobuf's JSON mapping (what palletctl plan --json and
// WMS integrations write, and what gRPC-JSON gateways forward) ->
// PreparePlanJob, the handler's validation over the server's defaults.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "palletdock/v1/palletdock_service.pb.h"
#include "proto/convert/json_io.h"
#include "server/plan_path_handler.h"
#include "tests/fuzz/expect_rejection.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace palletdock;
  static const server::ServerOptions options;
  v1::PlanPathCall call;
  const Status parsed =
      JsonToMessage(std::string_view(reinterpret_cast<const char*>(data), size), &call);
  if (!parsed.ok()) {
    fuzz::ExpectRejection(parsed);
    return 0;
  }
  StatusOr<server::PlanJob> job = server::PreparePlanJob(call, options);
  if (!job.ok()) {
    fuzz::ExpectRejection(job.status());
    return 0;
  }
  fuzz::Require(job->start.IsFinite(), "an accepted start is finite");
  fuzz::Require(job->goal.has_value() != job->pallet.has_value(), "exactly one target");
  fuzz::Require(job->sample_step >= 0.001, "an accepted sample step is at least 1 mm");
  return 0;
}
