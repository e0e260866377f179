#include "core/model/builtin_models.h"

namespace palletdock {
namespace {

// Nine blocks on a 3 x 3 grid: `xs` are the block-row centres along the entry
// direction, the outer columns sit flush with the pallet's sides.
std::vector<PalletBlock> NineBlockGrid(const double xs[3], double block_depth, double pallet_width,
                                       double outer_width, double centre_width) {
  const double outer_y = 0.5 * pallet_width - 0.5 * outer_width;
  std::vector<PalletBlock> blocks;
  for (int row = 0; row < 3; ++row) {
    blocks.push_back({xs[row], -outer_y, block_depth, outer_width});
    blocks.push_back({xs[row], 0.0, block_depth, centre_width});
    blocks.push_back({xs[row], outer_y, block_depth, outer_width});
  }
  return blocks;
}

// EPAL 1 / EUR pallet, EN 13698-1: 1200 x 800 x 144 mm, entered from the
// 800 mm face. Blocks 145 mm along the entry direction; outer blocks 100 mm
// wide, centre blocks 145 mm. Exactly the figures of docs/formats.md.
// Four-way: forks enter the 1200 mm sides too (openings of 382.5 mm
// between the 145 mm blocks).
StatusOr<PalletModel> Euro() {
  const double xs[3] = {0.0725, 0.600, 1.1275};
  return PalletModel::Create("euro", true, NineBlockGrid(xs, 0.145, 0.800, 0.100, 0.145),
                             {EntryFace::kShort, EntryFace::kLong});
}

// EPAL 6 half pallet, EPAL Technical Regulations (800 x 600 x 144 mm),
// entered from the 600 mm face. EPAL 6 uses the EPAL 1 block cross-sections,
// so the blocks are taken as 145 mm deep with 100 mm outer / 145 mm centre
// widths, the outer rows flush with the 800 mm length.
StatusOr<PalletModel> HalfEuro() {
  const double xs[3] = {0.0725, 0.400, 0.7275};
  return PalletModel::Create("half_euro", true, NineBlockGrid(xs, 0.145, 0.600, 0.100, 0.145),
                             {EntryFace::kShort, EntryFace::kLong});
}

// GMA 48 x 40 in stringer pallet (NWPCA Uniform Standard for Wood Pallets,
// ANSI MH1): three 1-1/2 x 3-1/2 x 48 in stringers under 40 in deckboards,
// entered from the 40 in face. The scan plane cuts the stringers along their
// whole 48 in length; the bottom notches are below a typical scan plane.
// Two-way: the stringers close its sides, so only the 40 in ends are entered.
StatusOr<PalletModel> Gma48x40() {
  constexpr double kInch = 0.0254;
  const double depth = 48.0 * kInch, width = 40.0 * kInch, stringer = 1.5 * kInch;
  const double outer_y = 0.5 * width - 0.5 * stringer;
  return PalletModel::Create("gma_48x40", true,
                             {{0.5 * depth, -outer_y, depth, stringer},
                              {0.5 * depth, 0.0, depth, stringer},
                              {0.5 * depth, outer_y, depth, stringer}},
                             {EntryFace::kShort});
}

}  // namespace

std::vector<std::string> BuiltinModelNames() { return {"euro", "half_euro", "gma_48x40"}; }

StatusOr<PalletModel> BuiltinModel(const std::string& name) {
  if (name == "euro") return Euro();
  if (name == "half_euro") return HalfEuro();
  if (name == "gma_48x40") return Gma48x40();
  std::string known;
  for (const std::string& n : BuiltinModelNames()) known += (known.empty() ? "" : ", ") + n;
  return Status::NotFound("unknown pallet model '" + name + "' (built-in models: " + known +
                          "; or give a model file path)");
}

}  // namespace palletdock
