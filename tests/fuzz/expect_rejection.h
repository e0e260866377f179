#ifndef PALLETDOCK_TESTS_FUZZ_EXPECT_REJECTION_H_
#define PALLETDOCK_TESTS_FUZZ_EXPECT_REJECTION_H_

#include <cstdio>
#include <cstdlib>

#include "core/common/status.h"

namespace palletdock::fuzz {

// Bad input must come back as the product's "your input is wrong" answers
// (InvalidArgument, or NotFound for a named thing that does not exist) with a
// message that says what is wrong; anything else (Internal, an empty message)
// is a bug the fuzzer should report, so it aborts.
inline void ExpectRejection(const Status& status) {
  if (status.ok()) return;
  const bool input_error =
      status.code() == StatusCode::kInvalidArgument || status.code() == StatusCode::kNotFound;
  if (input_error && !status.message().empty()) return;
  std::fprintf(stderr, "bad input was not rejected as bad input: %s\n", status.ToString().c_str());
  std::abort();
}

// A property of accepted input that must hold (a round trip, a limit).
inline void Require(bool holds, const char* what) {
  if (holds) return;
  std::fprintf(stderr, "property violated: %s\n", what);
  std::abort();
}

}  // namespace palletdock::fuzz

#endif  // PALLETDOCK_TESTS_FUZZ_EXPECT_REJECTION_H_
