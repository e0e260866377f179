#ifndef PALLETDOCK_PROTO_CONVERT_LOCALIZE_ADAPTER_H_
#define PALLETDOCK_PROTO_CONVERT_LOCALIZE_ADAPTER_H_

#include <string>

#include "core/common/status.h"
#include "core/localize/localizer.h"
#include "palletdock/v1/localize.pb.h"

namespace palletdock {

// The request's structure: every scan's geometry fields and the prior's
// x, y, theta present; a search window only together with a prior (without
// one the localizer detects over the whole scan, so a window would be
// silently ignored). Unset search fields take docs/formats.md's defaults.
// Values are checked by ValidateLocalizeRequest, not here. The model field
// is not part of the core request: see ResolveModel.
StatusOr<LocalizeRequest> RequestFromProto(const v1::LocalizeRequest& request);

// `model` is the built-in name or model file path to write; the search
// window is written only with a prior.
v1::LocalizeRequest RequestToProto(const LocalizeRequest& request, const std::string& model);

// The covariance is the Monte Carlo one when the localizer computed it (the
// caller asked for it), else the analytic one; row-major over (x, y, theta).
v1::LocalizeVerdict VerdictToProto(LocalizeVerdict verdict);
v1::RejectionCode RejectionCodeToProto(RejectionCode code);
LocalizeVerdict VerdictFromProto(v1::LocalizeVerdict verdict);

v1::LocalizedPallet PalletToProto(const LocalizedPallet& pallet);

v1::RejectedCandidate RejectedToProto(const RejectedCandidate& candidate);

// docs/formats.md's localize result: pose, covariance and match_ratio of the
// best pallet only when accepted, reason only when not, elapsed_ms from the
// diagnostics.
v1::LocalizeResult ResultToProto(const std::string& file, const LocalizeResult& result);

}  // namespace palletdock

#endif  // PALLETDOCK_PROTO_CONVERT_LOCALIZE_ADAPTER_H_
