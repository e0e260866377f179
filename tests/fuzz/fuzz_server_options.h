#ifndef PALLETDOCK_TESTS_FUZZ_FUZZ_SERVER_OPTIONS_H_
#define PALLETDOCK_TESTS_FUZZ_FUZZ_SERVER_OPTIONS_H_

#include "server/server_options.h"

namespace palletdock::fuzz {

// palletdockd's defaults with smaller image limits (limits.max_image_bytes,
// limits.max_image_pixels, both config keys): the code path is the server's,
// but a decoded image costs the fuzzer milliseconds rather than the tenths of
// a second a 16-megapixel one would, and a too-big image still exercises the
// limit checks.
inline server::ServerOptions FuzzServerOptions() {
  server::ServerOptions options;
  options.limits.max_image_bytes = 1 << 20;
  options.limits.max_image_pixels = 1 << 20;
  return options;
}

}  // namespace palletdock::fuzz

#endif  // PALLETDOCK_TESTS_FUZZ_FUZZ_SERVER_OPTIONS_H_
