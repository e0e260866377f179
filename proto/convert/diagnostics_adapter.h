#ifndef PALLETDOCK_PROTO_CONVERT_DIAGNOSTICS_ADAPTER_H_
#define PALLETDOCK_PROTO_CONVERT_DIAGNOSTICS_ADAPTER_H_

#include "core/localize/localizer.h"
#include "palletdock/v1/palletdock_service.pb.h"

namespace palletdock {

// What a localization saw and how hard it searched (docs/api.md's
// LocalizeDiagnostics), for the Localize reply and the Dock stream's
// localizations alike. The times of the call around the localization
// (queue_seconds, total_seconds) are the caller's to add.
v1::LocalizeDiagnostics DiagnosticsToProto(const LocalizeDiagnostics& diagnostics);

}  // namespace palletdock

#endif  // PALLETDOCK_PROTO_CONVERT_DIAGNOSTICS_ADAPTER_H_
