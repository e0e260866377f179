#ifndef PALLETDOCK_SERVER_LOG_H_
#define PALLETDOCK_SERVER_LOG_H_

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "core/common/capped_text.h"

namespace palletdock::server {

using LogFields = std::vector<std::pair<std::string, std::string>>;

// Writes one structured log line to stderr in logfmt
// ("ts=2026-12-14T21:00:00.123Z event=rpc rpc=Localize code=OK ..."), values
// quoted when they hold spaces or quotes. One line per request or stream
// event, whole lines even when threads log at once (every value passed
// through CappedText(value, kMaxLogValueBytes) first, so a client's 1 MB
// name or a NUL in it neither floods nor cuts the line), so that log tools can
// filter by truck or outcome.
void LogEvent(const std::string& event, const LogFields& fields);

// Longest log field value and error message echoed to a client.
inline constexpr size_t kMaxLogValueBytes = 1024;
inline constexpr size_t kMaxErrorMessageBytes = 512;

// "%.3f" of seconds as milliseconds, for log fields.
std::string Millis(double seconds);

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_LOG_H_
