#include "core/model/model_deviation.h"

#include <algorithm>
#include <cmath>

namespace palletdock {
std::vector<BlockRow> BlockRows(const PalletModel& model) {
  std::vector<int> order(model.blocks().size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return model.blocks()[a].x < model.blocks()[b].x; });
  // Blocks overlapping by most of their depth along x stand side by side:
  // a real pallet's blocks, each a centimetre or two off its row, still
  // form the rows of the drawing.
  std::vector<BlockRow> rows;
  for (const int i : order) {
    const PalletBlock& b = model.blocks()[i];
    const double same_row =
        rows.empty() ? 0.0
                     : 0.5 * std::min(b.depth, model.blocks()[rows.back().blocks.front()].depth);
    if (rows.empty() || b.x - rows.back().x >= same_row) rows.push_back({b.x, {}});
    rows.back().blocks.push_back(i);
  }
  return rows;
}

StatusOr<PalletModel> WithDeviation(const PalletModel& model, const ModelDeviation& deviation) {
  const std::vector<BlockRow> rows = BlockRows(model);
  const std::vector<double> row_offsets =
      deviation.row_offsets.empty() ? std::vector<double>(rows.size(), 0.0) : deviation.row_offsets;
  if (!std::isfinite(deviation.width_scale) || std::abs(deviation.width_scale) > 0.5)
    return Status::InvalidArgument("width_scale: must be finite and within +-0.5");
  if (row_offsets.size() != rows.size()) {
    return Status::InvalidArgument("row_offsets: " + std::to_string(row_offsets.size()) +
                                   " offsets for a model of " + std::to_string(rows.size()) +
                                   " block rows");
  }
  std::vector<PalletBlock> blocks = model.blocks();
  for (size_t r = 0; r < rows.size(); ++r) {
    if (!std::isfinite(row_offsets[r]) || std::abs(row_offsets[r]) > 1.0)
      return Status::InvalidArgument("row_offsets[" + std::to_string(r) +
                                     "]: must be finite and within 1 m");
    for (const int i : rows[r].blocks) blocks[i].x += row_offsets[r];
  }
  for (const std::vector<double>* offsets : {&deviation.block_dx, &deviation.block_dy}) {
    if (offsets->empty()) continue;
    if (offsets->size() != blocks.size())
      return Status::InvalidArgument("block offsets: " + std::to_string(offsets->size()) +
                                     " offsets for a model of " + std::to_string(blocks.size()) +
                                     " blocks");
    for (const double o : *offsets)
      if (!std::isfinite(o) || std::abs(o) > 0.2)
        return Status::InvalidArgument("block offsets: must be finite and within 0.2 m");
  }
  for (size_t i = 0; i < blocks.size(); ++i) {
    if (!deviation.block_dx.empty()) blocks[i].x += deviation.block_dx[i];
    if (!deviation.block_dy.empty()) blocks[i].y += deviation.block_dy[i];
  }
  if (!std::isfinite(deviation.block_scale) || deviation.block_scale <= -0.9 ||
      deviation.block_scale > 0.5)
    return Status::InvalidArgument("block_scale: must be finite and in (-0.9, 0.5]");
  for (PalletBlock& b : blocks) {
    b.y *= 1.0 + deviation.width_scale;
    const double front = b.x - 0.5 * b.depth;
    b.width *= 1.0 + deviation.block_scale;
    b.depth *= 1.0 + deviation.block_scale;
    b.x = front + 0.5 * b.depth;
  }
  // Create() checks that no rows were pushed into each other and that the
  // front face is still at x = 0.
  return PalletModel::Create(model.name(), model.symmetric_half_turn(), std::move(blocks),
                             model.entry_faces());
}

}  // namespace palletdock
