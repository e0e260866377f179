// palletdockd: the palletdock gRPC server. See `palletdockd --help`.
#include <signal.h>

#include <cstdio>
#include <string>
#include <vector>

#include "server/allocator_tuning.h"
#include "server/log.h"
#include "server/palletdock_server.h"
#include "server/server_options.h"

int main(int argc, char** argv) {
  using namespace palletdock::server;
  const std::vector<std::string> args(argv + 1, argv + argc);
  if (args.size() == 1 && args[0] == "--version") {
    std::printf("palletdockd %s\n", PALLETDOCK_VERSION);
    return 0;
  }
  const auto parsed = ParseServerCommandLine(args);
  if (!parsed.ok()) {
    std::fprintf(stderr, "palletdockd: %s\n", parsed.status().message().c_str());
    return 2;
  }
  if (parsed->help) {
    std::fputs(ServerUsage().c_str(), stdout);
    return 0;
  }
  TuneAllocatorForServing();
  // Block the stop signals in every thread (gRPC's included, created after
  // this) so that only sigwait below sees them.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  auto server = PalletdockServer::Start(parsed->options);
  if (!server.ok()) {
    std::fprintf(stderr, "palletdockd: %s\n", server.status().message().c_str());
    return 1;
  }
  std::printf("palletdockd listening on %s", (*server)->address().c_str());
  if ((*server)->metrics_port() > 0)
    std::printf(", metrics on port %d (/metrics)", (*server)->metrics_port());
  std::printf("\n");
  std::printf(
      "call it with: palletctl localize --server %s REQUEST.json | palletctl plan --server %s "
      "--pallet x,y,theta | palletctl dock --server %s --simulate\n",
      (*server)->address().c_str(), (*server)->address().c_str(), (*server)->address().c_str());
  std::fflush(stdout);

  int signal_number = 0;
  sigwait(&stop_signals, &signal_number);
  LogEvent("signal", {{"signal", signal_number == SIGTERM ? "SIGTERM" : "SIGINT"}});
  (*server)->Shutdown(parsed->options.drain_seconds);
  return 0;
}
