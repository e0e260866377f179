// A Localize call as palletdockd receives it: binary v1::LocalizeCall (what
// gRPC hands the handler after deserialising) -> PrepareLocalizeJob, the
// handler's validation and translation (limits, options, model, request,
// image and calibration, colour filter).
#include <cstddef>
#include <cstdint>

#include "palletdock/v1/palletdock_service.pb.h"
#include "server/localize_handler.h"
#include "tests/fuzz/expect_rejection.h"
#include "tests/fuzz/fuzz_server_options.h"
#include "tests/fuzz/quiet_protobuf_log.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace palletdock;
  static const bool quiet = fuzz::QuietProtobufLog();
  (void)quiet;
  static const server::ServerOptions options = fuzz::FuzzServerOptions();
  v1::LocalizeCall call;
  // gRPC answers bytes that do not parse with INTERNAL before the handler runs.
  if (!call.ParseFromArray(data, static_cast<int>(size))) return 0;
  StatusOr<LocalizeJob> job = server::PrepareLocalizeJob(call, options);
  if (!job.ok()) {
    fuzz::ExpectRejection(job.status());
    return 0;
  }
  fuzz::Require(job->model != nullptr, "an accepted call has a model");
  fuzz::Require(ValidateLocalizeRequest(*job->request).ok(), "an accepted request is valid");
  fuzz::Require(
      static_cast<int>(job->request->scans.size()) <= options.limits.max_scans_per_request,
      "an accepted call is within limits.max_scans_per_request");
  return 0;
}
