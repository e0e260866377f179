// palletctl: the command-line client of palletdock.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "client/palletctl/commands.h"

namespace palletdock::palletctl {
namespace {

struct Command {
  const char* name;
  int (*run)(const std::vector<std::string>&);
  const char* summary;
};

constexpr Command kCommands[] = {
    {"localize", RunLocalize, "find the pallet in laser scans (request JSON files)"},
    {"simulate-scan", RunSimulateScan, "write a simulated scene as request files with its truth"},
    {"plan", RunPlan, "plan a polynomial-curvature path to a posture or a pallet"},
    {"simulate-dock", RunSimulateDock, "closed-loop PC-Sliding docking in simulation, with plot"},
    {"dock", RunDock, "dock a simulated or replayed truck through a palletdockd Dock stream"},
    {"bench", RunBench, "load palletdockd: throughput and latency percentiles"},
    {"calibrate", RunCalibrate, "camera intrinsics, and LIDAR-camera extrinsics (Zhang & Pless)"},
    {"model", RunModel, "fit a site's real pallet geometry from scans (model fit)"},
};

void PrintUsage(std::FILE* out) {
  std::fprintf(out, "usage: palletctl COMMAND [OPTIONS]\n\ncommands:\n");
  for (const Command& c : kCommands) std::fprintf(out, "  %-15s %s\n", c.name, c.summary);
  std::fprintf(out,
               "\n'palletctl COMMAND --help' explains a command's options; 'palletctl "
               "--version' prints the version.\n");
}

// Edits (insertions, deletions, substitutions) from `a` to `b`.
size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t substitution = diagonal + (a[i - 1] == b[j - 1] ? 0 : 1);
      diagonal = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, substitution});
    }
  }
  return row[b.size()];
}

// The command `name` was most likely meant to be ("localise": localize),
// or nullptr when none is within two edits.
const char* Suggestion(const std::string& name) {
  const char* best = nullptr;
  size_t best_distance = 3;
  for (const Command& c : kCommands) {
    const size_t d = EditDistance(name, c.name);
    if (d < best_distance) {
      best = c.name;
      best_distance = d;
    }
  }
  return best;
}

}  // namespace
}  // namespace palletdock::palletctl

int main(int argc, char** argv) {
  using namespace palletdock::palletctl;
  if (argc < 2) {
    PrintUsage(stderr);
    return kExitBadInput;
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    PrintUsage(stdout);
    return kExitOk;
  }
  if (name == "--version" || name == "version") {
    std::printf("palletctl %s\n", PALLETDOCK_VERSION);
    return kExitOk;
  }
  const std::vector<std::string> args(argv + 2, argv + argc);
  for (const Command& c : kCommands) {
    if (name == c.name) return c.run(args);
  }
  if (const char* meant = Suggestion(name)) {
    std::fprintf(stderr, "palletctl: unknown command '%s'; did you mean '%s'? (see palletctl --help)\n",
                 name.c_str(), meant);
    return kExitBadInput;
  }
  std::fprintf(stderr, "palletctl: unknown command '%s'\n\n", name.c_str());
  PrintUsage(stderr);
  return kExitBadInput;
}
