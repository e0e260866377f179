#include "core/model/model_deviation.h"

#include <algorithm>
#include <cmath>

namespace palletdock {
namespace {

constexpr double kSameRow = 0.01;

}  // namespace

std::vector<BlockRow> BlockRows(const PalletModel& model) {
  std::vector<int> order(model.blocks().size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return model.blocks()[a].x < model.blocks()[b].x;
  });
  std::vector<BlockRow> rows;
  for (const int i : order) {
    const double x = model.blocks()[i].x;
    if (rows.empty() || x - rows.back().x > kSameRow) rows.push_back({x, {}});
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
  return PalletModel::Create(model.name(), model.symmetric_half_turn(), std::move(blocks));
}

}  // namespace palletdock
