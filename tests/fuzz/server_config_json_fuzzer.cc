// palletdockd's --config file: ParseServerCommandLine({"--config", FILE}),
// the JSON -> v1::ServerConfig -> ServerOptions loader and its validation.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "server/server_options.h"
#include "tests/fuzz/expect_rejection.h"
#include "tests/fuzz/scratch_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace palletdock;
  static fuzz::ScratchFile file("palletdockd.json");
  StatusOr<server::ServerCommandLine> parsed =
      server::ParseServerCommandLine({"--config", file.Write(data, size)});
  if (!parsed.ok()) {
    fuzz::ExpectRejection(parsed.status());
    return 0;
  }
  std::string error;
  fuzz::Require(parsed->options.IsValid(&error), "accepted options are valid");
  return 0;
}
