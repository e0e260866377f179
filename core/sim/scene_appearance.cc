#include "core/sim/scene_appearance.h"

#include <cmath>

#include "core/common/option_checks.h"
#include "core/common/random.h"

namespace palletdock {
namespace {

// Industrial paint and packaging colours, none of them wood-like.
const Eigen::Vector3d kOtherColours[] = {
    {0.15, 0.30, 0.65},  // blue
    {0.70, 0.15, 0.12},  // red
    {0.20, 0.50, 0.25},  // green
    {0.50, 0.50, 0.52},  // grey
    {0.88, 0.88, 0.86},  // white
    {0.12, 0.12, 0.13},  // black
    {0.88, 0.76, 0.15},  // yellow
};
constexpr int kOtherColourCount = sizeof(kOtherColours) / sizeof(kOtherColours[0]);

ObjectLook Clutter(Rng& rng, const AppearanceOptions& options, double height) {
  ObjectLook look;
  look.height = height;
  if (rng.Bernoulli(options.wood_like_probability)) {
    // The original draw for the original look, so seeded scenes render
    // as they did.
    if (options.pallet_look == PalletLook::kSimulatedWood) {
      look.colour = WoodColour(rng.Uniform(), rng.Uniform(), rng.Uniform());
    } else {
      const double u1 = rng.Uniform(), u2 = rng.Uniform();
      look.colour = KraftColour(u1, u2);
    }
    look.wood_like = true;
  } else {
    const Eigen::Vector3d base = kOtherColours[rng.UniformIndex(kOtherColourCount)];
    // Faded or dirty paint: a little brightness variation.
    look.colour = (base * rng.Uniform(0.85, 1.1)).cwiseMin(1.0);
  }
  return look;
}

}  // namespace

bool AppearanceOptions::IsValid(std::string* error) const {
  if (!(wood_like_probability >= 0.0 && wood_like_probability <= 1.0))
    return OptionError(error, "wood_like_probability: must be in [0, 1]");
  if (!(std::isfinite(box_min_height) && box_min_height > 0.0))
    return OptionError(error, "box_min_height: must be positive");
  if (!(std::isfinite(box_max_height) && box_max_height >= box_min_height && box_max_height < 50))
    return OptionError(error, "box_max_height: must be in [box_min_height, 50)");
  if (!(std::isfinite(pipe_height) && pipe_height > 0.0 && pipe_height < 50))
    return OptionError(error, "pipe_height: must be in (0, 50)");
  if (!(std::isfinite(wall_height) && wall_height > 0.0 && wall_height < 50))
    return OptionError(error, "wall_height: must be in (0, 50)");
  return true;
}

Eigen::Vector3d WoodColour(double u1, double u2, double u3) {
  // Spruce and pine from fresh (light yellow-brown) to aged (darker, redder).
  const double lightness = 0.85 + 0.25 * u1;
  const double redness = 0.06 * (u2 - 0.5);
  const double yellowness = 0.06 * (u3 - 0.5);
  return (lightness * Eigen::Vector3d(0.66 + redness, 0.50, 0.32 - yellowness)).cwiseMin(1.0);
}

const char* PalletLookName(PalletLook look) {
  switch (look) {
    case PalletLook::kSimulatedWood:
      return "simulated-wood";
    case PalletLook::kNewPine:
      return "new-pine";
    case PalletLook::kBrown:
      return "brown";
    case PalletLook::kGreyWood:
      return "grey-wood";
    case PalletLook::kBlue:
      return "blue";
    case PalletLook::kRed:
      return "red";
    case PalletLook::kPlastic:
      return "plastic";
  }
  return "?";
}

StatusOr<PalletLook> ParsePalletLook(const std::string& name) {
  std::string names;
  for (PalletLook look : kAllPalletLooks) {
    if (name == PalletLookName(look)) return look;
    names += (names.empty() ? "" : ", ") + std::string(PalletLookName(look));
  }
  return Status::InvalidArgument("'" + name + "' is not a pallet look (" + names + ")");
}

Eigen::Vector3d KraftColour(double u1, double u2) {
  // Brown packaging board: more saturated and orange than sawn wood.
  const double lightness = 0.8 + 0.3 * u1;
  return (lightness * Eigen::Vector3d(0.68 + 0.04 * (u2 - 0.5), 0.46, 0.24)).cwiseMin(1.0);
}

Eigen::Vector3d PalletColour(PalletLook look, double u1, double u2, double u3) {
  // Brightness +-10 % and two small tints per pallet: no two boards alike.
  const double lightness = 0.9 + 0.2 * u1;
  const Eigen::Vector3d tint(0.03 * (u2 - 0.5), 0.0, 0.03 * (u3 - 0.5));
  Eigen::Vector3d base = Eigen::Vector3d::Constant(0.5);
  switch (look) {
    case PalletLook::kSimulatedWood:
      return WoodColour(u1, u2, u3);
    case PalletLook::kNewPine:
      base = {0.80, 0.78, 0.50};
      break;
    case PalletLook::kBrown:
      base = {0.42, 0.31, 0.21};
      break;
    case PalletLook::kGreyWood:
      base = {0.56, 0.54, 0.49};
      break;
    case PalletLook::kBlue:
      base = {0.05, 0.33, 0.62};
      break;
    case PalletLook::kRed:
      base = {0.62, 0.13, 0.10};
      break;
    case PalletLook::kPlastic:
      base = {0.66, 0.67, 0.69};
      break;
  }
  return (lightness * (base + tint)).cwiseMax(0.0).cwiseMin(1.0);
}

SceneAppearance DrawAppearance(const Scene& scene, std::uint64_t seed,
                               const AppearanceOptions& options) {
  Rng rng(Rng::Derive(seed, 7));
  SceneAppearance look;
  for (size_t i = 0; i < scene.pallets.size(); ++i) {
    ObjectLook pallet;
    if (options.pallet_look == PalletLook::kSimulatedWood) {
      pallet.colour = WoodColour(rng.Uniform(), rng.Uniform(), rng.Uniform());
    } else {
      const double u1 = rng.Uniform(), u2 = rng.Uniform(), u3 = rng.Uniform();
      pallet.colour = PalletColour(options.pallet_look, u1, u2, u3);
    }
    pallet.height = 0.144;
    pallet.wood_like = true;
    look.pallets.push_back(pallet);
  }
  for (size_t i = 0; i < scene.boxes.size(); ++i)
    look.boxes.push_back(
        Clutter(rng, options, rng.Uniform(options.box_min_height, options.box_max_height)));
  for (size_t i = 0; i < scene.pipes.size(); ++i)
    look.pipes.push_back(Clutter(rng, options, options.pipe_height));
  for (size_t i = 0; i < scene.walls.size(); ++i) {
    ObjectLook wall;
    wall.colour = Eigen::Vector3d(0.78, 0.78, 0.74) * rng.Uniform(0.9, 1.05);
    wall.height = options.wall_height;
    look.walls.push_back(wall);
  }
  look.floor_colour *= rng.Uniform(0.9, 1.1);
  return look;
}

}  // namespace palletdock
