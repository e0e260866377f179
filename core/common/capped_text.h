#ifndef PALLETDOCK_CORE_COMMON_CAPPED_TEXT_H_
#define PALLETDOCK_CORE_COMMON_CAPPED_TEXT_H_

#include <cstddef>
#include <string>

namespace palletdock {

// `text` made safe to echo (in a grpc-message, a log line, an error naming a
// client's value): control characters and NUL become '?', and beyond
// `max_bytes` it is cut (at a UTF-8 character boundary) with
// "...[N bytes cut]" appended.
std::string CappedText(const std::string& text, size_t max_bytes);

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_COMMON_CAPPED_TEXT_H_
