#include "core/model/entry_face.h"

namespace palletdock {

std::string_view EntryFaceName(EntryFace face) {
  switch (face) {
    case EntryFace::kShort:
      return "short";
    case EntryFace::kLong:
      return "long";
  }
  return "short";
}

std::optional<EntryFace> EntryFaceFromName(std::string_view name) {
  if (name == "short") return EntryFace::kShort;
  if (name == "long") return EntryFace::kLong;
  return std::nullopt;
}

}  // namespace palletdock
