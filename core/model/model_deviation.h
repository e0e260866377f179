#ifndef PALLETDOCK_CORE_MODEL_MODEL_DEVIATION_H_
#define PALLETDOCK_CORE_MODEL_MODEL_DEVIATION_H_

#include <vector>

#include "core/common/status.h"
#include "core/model/pallet_model.h"

namespace palletdock {

// The blocks of a model that stand side by side across the entry direction
// (equal centre x), nearest to the front face first. A EUR pallet has three
// rows of three blocks; a stringer pallet one row of three stringers.
struct BlockRow {
  double x = 0.0;                 // the row's block-centre x in the model
  std::vector<int> blocks;        // indices into PalletModel::blocks()
};

// Rows of `model`, front row first. Blocks whose centres lie within half a
// block depth (along x) of the row's first block share it: they overlap by
// most of their depth.
std::vector<BlockRow> BlockRows(const PalletModel& model);

// How a real pallet, as one scanner sees it, departs from its model's
// drawing. On real S3000 scans of EUR pallets the rows behind the front face
// stood 4-9 cm deeper than the EPAL figures (wear, non-EPAL copies) and, at
// close range, the blocks across the face stood up to 6 % wider apart (the
// scanner's range offset on dark wood stretches what it sees sideways), and
// the blocks showed up to a third narrower than drawn.
struct ModelDeviation {
  // Offset along x of each row of BlockRows (front row first, always 0 so
  // that the pallet frame stays on the front face), metres.
  std::vector<double> row_offsets;
  // Block centres across the face are at y * (1 + width_scale).
  double width_scale = 0.0;
  // Every block's width and depth are (1 + block_scale) times the drawing's,
  // its front face where the drawing has it: real blocks are worn, chamfered
  // or of a smaller section than EPAL's.
  double block_scale = 0.0;
  // Offset (x, y) of each block behind the front row, after the row offsets,
  // metres; empty means none. A real pallet's blocks are nailed where its
  // builder put them, each within centimetres of its row: one offset per row
  // leaves the others' faces outside a gate of the scanner's noise.
  std::vector<double> block_dx;
  std::vector<double> block_dy;
};

// `model` with `deviation` applied. An empty row_offsets means none.
// Errors: a wrong count, a non-finite value, or blocks moved into each other.
StatusOr<PalletModel> WithDeviation(const PalletModel& model, const ModelDeviation& deviation);

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_MODEL_MODEL_DEVIATION_H_
