#ifndef PALLETDOCK_PROTO_CONVERT_JSON_IO_H_
#define PALLETDOCK_PROTO_CONVERT_JSON_IO_H_

#include <google/protobuf/message.h>

#include <cstddef>
#include <string>
#include <string_view>

#include "core/common/status.h"

namespace palletdock {

// JSON files larger than this are refused before they are read: the largest
// honest request (100 scans of a few thousand beams) is a few MiB, and the
// limit bounds the memory one file can take.
inline constexpr std::size_t kMaxJsonFileBytes = 64u << 20;

// Rewrites what Python's json module and ROS tools write for non-finite
// numbers into protobuf's JSON forms, outside strings only: bare NaN,
// Infinity and -Infinity become "NaN", "Infinity", "-Infinity"; a null inside
// a "ranges" or "intensities" list becomes "NaN" (a no-return). Protobuf would
// otherwise reject the bare words and silently drop the nulls, which would
// shift every later beam to the wrong angle.
std::string QuoteNonFiniteNumbers(std::string_view json);

// Parses JSON text into `message` with protobuf's JSON mapping after
// QuoteNonFiniteNumbers. Unknown fields are errors. The InvalidArgument
// message names the field ("scans[0].foo: unknown field") or, for broken
// syntax, says "malformed JSON: ...".
Status JsonToMessage(std::string_view json, google::protobuf::Message* message);

// Reads a whole text file of at most `max_bytes`. NotFound when it does not
// exist; InvalidArgument when it is too large or not a regular file. Messages
// do not repeat the path: callers prefix it.
StatusOr<std::string> ReadTextFile(const std::string& path, std::size_t max_bytes);

// ReadTextFile (kMaxJsonFileBytes) then JsonToMessage; every error is
// prefixed with the path ("scene.json: scans[0].foo: unknown field").
Status ReadJsonFile(const std::string& path, google::protobuf::Message* message);

// One line of JSON in protobuf's JSON mapping, snake_case field names as
// docs/formats.md; unset fields are left out.
std::string MessageToJson(const google::protobuf::Message& message);

}  // namespace palletdock

#endif  // PALLETDOCK_PROTO_CONVERT_JSON_IO_H_
