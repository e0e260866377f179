#ifndef PALLETDOCK_TESTS_FUZZ_QUIET_PROTOBUF_LOG_H_
#define PALLETDOCK_TESTS_FUZZ_QUIET_PROTOBUF_LOG_H_

#include <google/protobuf/stubs/logging.h>

#include <string>

namespace palletdock::fuzz {

// protobuf logs an ERROR for every string field of invalid UTF-8 it refuses to
// parse (the parse still fails, which is what the targets check); at tens of
// thousands of inputs a second that log would be most of the run and bury the
// fuzzer's own output. FATAL messages still abort after the handler.
inline bool QuietProtobufLog() {
  google::protobuf::SetLogHandler(
      [](google::protobuf::LogLevel, const char*, int, const std::string&) {});
  return true;
}

}  // namespace palletdock::fuzz

#endif  // PALLETDOCK_TESTS_FUZZ_QUIET_PROTOBUF_LOG_H_
