#ifndef PALLETDOCK_CORE_MODEL_FORK_OPENINGS_H_
#define PALLETDOCK_CORE_MODEL_FORK_OPENINGS_H_

#include <optional>

#include "core/model/pallet_model.h"

namespace palletdock {

// Where the forks go across a pallet's front: between the inner sides of its
// front row's outer blocks (model frame y, metres). In front of it the
// approach must be clear.
struct ForkOpenings {
  double min_y = 0.0;
  double max_y = 0.0;
};

// Nothing for a model whose front row leaves no room between its outer
// blocks (one block, or blocks side by side).
std::optional<ForkOpenings> ForkOpeningsOf(const PalletModel& model);

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_MODEL_FORK_OPENINGS_H_
