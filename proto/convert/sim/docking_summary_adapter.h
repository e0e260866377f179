#ifndef PALLETDOCK_PROTO_CONVERT_SIM_DOCKING_SUMMARY_ADAPTER_H_
#define PALLETDOCK_PROTO_CONVERT_SIM_DOCKING_SUMMARY_ADAPTER_H_

#include <cstdint>
#include <string>

#include "core/sim/docking_simulation.h"
#include "palletdock/v1/planning.pb.h"

namespace palletdock {

// The summary of a simulated docking run; its plan sampled every
// `sample_step` metres. Apart from path_adapter.h (and in its own target,
// palletdock_proto_sim) because it is the one conversion of the simulator's
// types, which palletdockd does not link.
v1::DockingSimulationSummary DockingSummaryToProto(const DockingSimulationResult& result,
                                                   const std::string& vehicle, uint64_t seed,
                                                   double sample_step);

}  // namespace palletdock

#endif  // PALLETDOCK_PROTO_CONVERT_SIM_DOCKING_SUMMARY_ADAPTER_H_
