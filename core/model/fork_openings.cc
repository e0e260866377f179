#include "core/model/fork_openings.h"

#include <vector>

#include "core/model/model_deviation.h"

namespace palletdock {

std::optional<ForkOpenings> ForkOpeningsOf(const PalletModel& model) {
  const std::vector<BlockRow> rows = BlockRows(model);
  if (rows.empty()) return std::nullopt;
  // The front row's outermost block on each side, by its outer edge.
  const PalletBlock* low = nullptr;
  const PalletBlock* high = nullptr;
  for (const int b : rows.front().blocks) {
    const PalletBlock& block = model.blocks()[b];
    if (!low || block.y - 0.5 * block.width < low->y - 0.5 * low->width) low = &block;
    if (!high || block.y + 0.5 * block.width > high->y + 0.5 * high->width) high = &block;
  }
  const ForkOpenings openings{low->y + 0.5 * low->width, high->y - 0.5 * high->width};
  if (openings.min_y >= openings.max_y) return std::nullopt;
  return openings;
}

}  // namespace palletdock
