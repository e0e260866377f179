#ifndef PALLETDOCK_CORE_MODEL_ENTRY_FACE_H_
#define PALLETDOCK_CORE_MODEL_ENTRY_FACE_H_

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/geometry/pose2d.h"

namespace palletdock {

// A pair of opposite faces of a pallet that a fork may enter (docs/formats.md
// "Pallet model"). kShort: the faces at the model's x ends (its front face,
// x = 0, and the back); kLong: the faces at its y ends (its sides). A block
// pallet (EUR, half EUR) is four-way: both pairs have openings. A two-way
// stringer pallet is entered at its ends only: its sides are closed boards.
// For every built-in model, and any model drawn as docs/formats.md says
// (the front face across the shorter side), the names say the face's length.
enum class EntryFace { kShort, kLong };

// "short" or "long": the names of model files, results and the API.
std::string_view EntryFaceName(EntryFace face);
std::optional<EntryFace> EntryFaceFromName(std::string_view name);

// The entry faces of a model drawn the usual way, when a model file does not say.
inline std::vector<EntryFace> DefaultEntryFaces() { return {EntryFace::kShort}; }

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_MODEL_ENTRY_FACE_H_
