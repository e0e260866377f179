// palletdockd: the palletdock gRPC server. See `palletdockd --help`.
#include <signal.h>

#include <cstdio>
#include <string>
#include <vector>

#include "server/allocator_tuning.h"
#include "server/log.h"
#include "server/palletdock_server.h"
#include "server/server_options.h"
#include "server/server_settings.h"
#include "server/start_banner.h"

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
  if (parsed->print_config_table) {
    std::fputs(ServerConfigTable().c_str(), stdout);
    return 0;
  }
  TuneAllocatorForServing();
  // Block the stop signals in every thread (gRPC's included, created after
  // this) so that only sigwait below sees them.
  // SIGHUP (a closed terminal, or a supervisor's reload signal) drains and
  // stops like SIGTERM: there is no configuration to reload.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGHUP);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  // A log reader that goes away (a restarted log shipper) makes writes to
  // stdout/stderr fail with EPIPE instead of killing the server; the log
  // lines are lost, the calls are not.
  signal(SIGPIPE, SIG_IGN);

  auto server = PalletdockServer::Start(parsed->options);
  if (!server.ok()) {
    std::fprintf(stderr, "palletdockd: %s\n", server.status().message().c_str());
    return 1;
  }
  std::fputs(StartBanner((*server)->address(), parsed->options.metrics, (*server)->metrics_port(),
                         parsed->options.fleet_page, PalletctlCommand())
                 .c_str(),
             stdout);
  std::fflush(stdout);

  int signal_number = 0;
  sigwait(&stop_signals, &signal_number);
  LogEvent("signal", {{"signal", signal_number == SIGTERM  ? "SIGTERM"
                                 : signal_number == SIGHUP ? "SIGHUP"
                                                           : "SIGINT"}});
  (*server)->Shutdown(parsed->options.drain_seconds);
  return 0;
}
