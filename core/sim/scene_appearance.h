#ifndef PALLETDOCK_CORE_SIM_SCENE_APPEARANCE_H_
#define PALLETDOCK_CORE_SIM_SCENE_APPEARANCE_H_

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/sim/scene.h"

namespace palletdock {

// What the camera needs beyond the planar scene: each object's colour and
// height. Colours are display RGB in [0, 1].
struct ObjectLook {
  Eigen::Vector3d colour = Eigen::Vector3d::Constant(0.5);
  double height = 1.0;  // metres above the floor
  bool wood_like = false;
};

struct SceneAppearance {
  std::vector<ObjectLook> pallets;  // one per scene.pallets
  std::vector<ObjectLook> boxes;    // one per scene.boxes
  std::vector<ObjectLook> pipes;    // one per scene.pipes
  std::vector<ObjectLook> walls;    // one per scene.walls
  Eigen::Vector3d floor_colour = Eigen::Vector3d(0.52, 0.52, 0.50);
  Eigen::Vector3d background_colour = Eigen::Vector3d(0.70, 0.70, 0.68);
};

// How the scene's pallets look. kSimulatedWood is the renderer's original
// spread of wood tones (the shipped default colour model was learned on
// it); the others are the looks real sites mix.
enum class PalletLook {
  kSimulatedWood,
  kNewPine,   // fresh, pale greenish yellow
  kBrown,     // weathered, dark brown
  kGreyWood,  // old, sun-bleached grey
  kBlue,      // painted pool pallet
  kRed,       // painted pool pallet
  kPlastic,   // light grey HDPE
};

// Every look, for tests that cover them all.
inline constexpr PalletLook kAllPalletLooks[] = {
    PalletLook::kSimulatedWood, PalletLook::kNewPine, PalletLook::kBrown,  PalletLook::kGreyWood,
    PalletLook::kBlue,          PalletLook::kRed,     PalletLook::kPlastic};

// "simulated-wood", "new-pine", "brown", "grey-wood", "blue", "red", "plastic".
const char* PalletLookName(PalletLook look);

// The look of a name above; InvalidArgument listing the names otherwise.
StatusOr<PalletLook> ParsePalletLook(const std::string& name);

// A random colour of `look` (u1..u3 uniform in [0, 1]: brightness and two
// tints): per-pallet variation of one look.
Eigen::Vector3d PalletColour(PalletLook look, double u1, double u2, double u3);

struct AppearanceOptions {
  PalletLook pallet_look = PalletLook::kSimulatedWood;

  // Chance that a box or pipe has the colour of pallet wood (cardboard,
  // plywood crates): then only the LIDAR can tell it from the pallet. With
  // kSimulatedWood pallets such clutter takes the pallets' own wood tones;
  // with the other looks it is kraft cardboard (KraftColour), near but not
  // equal to wood.
  double wood_like_probability = 0.05;
  double box_min_height = 0.3;
  double box_max_height = 1.5;
  double pipe_height = 3.0;
  double wall_height = 2.5;

  // Checks every field; the message names the first bad one.
  bool IsValid(std::string* error) const;
};

// A plausible look for every object of `scene`: pallets in varied tones of
// options.pallet_look; boxes and pipes in industrial colours (blue, red, green, grey,
// white, black, yellow) or, rarely, wood-like; grey walls and floor.
// The same seed gives the same look.
SceneAppearance DrawAppearance(const Scene& scene, std::uint64_t seed,
                               const AppearanceOptions& options = {});

// A random pallet-wood colour, the tones DrawAppearance uses (for labelled
// samples and tests).
Eigen::Vector3d WoodColour(double u1, double u2, double u3);

// A random kraft cardboard colour (brown packaging).
Eigen::Vector3d KraftColour(double u1, double u2);

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_SIM_SCENE_APPEARANCE_H_
