#ifndef PALLETDOCK_CORE_LOCALIZE_NELDER_MEAD_H_
#define PALLETDOCK_CORE_LOCALIZE_NELDER_MEAD_H_

#include "core/geometry/pose2d.h"
#include "core/localize/energy_function.h"
#include "core/localize/localizer_options.h"

namespace palletdock {

struct NelderMeadResult {
  Pose2d pose;
  double energy = 0.0;
};

// Derivative-free local search of the energy from `start` (as the paper: Nelder &
// Mead 1965, so that no gradient of eq. (1) is needed). OpenCV's
// DownhillSolver does the simplex work.
// How far a local minimisation's origin moves from its start, at most, for
// the points it can feel to be known beforehand (EnergyFunction::Near): its
// first simplex spans 2 cm and 0.02 rad, and a right candidate settles
// within centimetres.
constexpr double kLocalSearchTravel = 0.3;

NelderMeadResult NelderMeadMinimize(const EnergyFunction& energy, const Pose2d& start,
                                    const NelderMeadOptions& options, double step_scale = 1.0);

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_LOCALIZE_NELDER_MEAD_H_
