#ifndef PALLETDOCK_CLIENT_PALLETCTL_COMMANDS_H_
#define PALLETDOCK_CLIENT_PALLETCTL_COMMANDS_H_

#include <string>
#include <vector>

namespace palletdock::palletctl {

// Exit statuses of docs/formats.md.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitBadInput = 2;

// Each sub-command takes the arguments after its name and returns the exit
// status. They print their own help for --help.
int RunLocalize(const std::vector<std::string>& args);
int RunSimulateScan(const std::vector<std::string>& args);
int RunPlan(const std::vector<std::string>& args);
int RunSimulateDock(const std::vector<std::string>& args);
int RunDock(const std::vector<std::string>& args);
int RunBench(const std::vector<std::string>& args);
int RunCalibrate(const std::vector<std::string>& args);
int RunModel(const std::vector<std::string>& args);
// `palletctl calibrate colour ...` (RunCalibrate hands it over).
int RunCalibrateColour(const std::vector<std::string>& args);

}  // namespace palletdock::palletctl

#endif  // PALLETDOCK_CLIENT_PALLETCTL_COMMANDS_H_
