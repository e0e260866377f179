#include "proto/convert/model_adapter.h"

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/common/capped_text.h"
#include "core/model/builtin_models.h"
#include "proto/convert/json_io.h"

namespace palletdock {
namespace {

std::string BuiltinNameList() {
  std::string names;
  for (const std::string& n : BuiltinModelNames()) names += (names.empty() ? "" : ", ") + n;
  return names;
}

bool IsBuiltinName(const std::string& name) {
  for (const std::string& n : BuiltinModelNames()) {
    if (n == name) return true;
  }
  return false;
}

// A name with a directory separator or a .json suffix is meant as a file,
// so a typo in it reports a missing file rather than an unknown model.
bool LooksLikePath(const std::string& name) {
  const std::string kSuffix = ".json";
  return name.find('/') != std::string::npos ||
         (name.size() >= kSuffix.size() &&
          name.compare(name.size() - kSuffix.size(), kSuffix.size(), kSuffix) == 0);
}

}  // namespace

StatusOr<PalletModel> ModelFromProto(const v1::PalletModel& model) {
  if (model.name().empty()) return Status::InvalidArgument("name: missing or empty");
  if (!model.has_symmetric_half_turn())
    return Status::InvalidArgument("symmetric_half_turn: missing (true or false)");
  std::vector<PalletBlock> blocks;
  for (int i = 0; i < model.blocks_size(); ++i) {
    const v1::PalletBlock& b = model.blocks(i);
    const std::string field = "blocks[" + std::to_string(i) + "]";
    if (!b.has_x()) return Status::InvalidArgument(field + ".x: missing");
    if (!b.has_y()) return Status::InvalidArgument(field + ".y: missing");
    if (!b.has_depth()) return Status::InvalidArgument(field + ".depth: missing");
    if (!b.has_width()) return Status::InvalidArgument(field + ".width: missing");
    blocks.push_back({b.x(), b.y(), b.depth(), b.width()});
  }
  std::vector<EntryFace> entry_faces;
  for (int i = 0; i < model.entry_faces_size(); ++i) {
    const std::optional<EntryFace> face = EntryFaceFromName(model.entry_faces(i));
    if (!face)
      return Status::InvalidArgument("entry_faces[" + std::to_string(i) + "]: '" +
                                     CappedText(model.entry_faces(i), 64) +
                                     "' is no entry face (short or long)");
    entry_faces.push_back(*face);
  }
  if (entry_faces.empty()) entry_faces = DefaultEntryFaces();
  return PalletModel::Create(model.name(), model.symmetric_half_turn(), std::move(blocks),
                             std::move(entry_faces));
}

v1::PalletModel ModelToProto(const PalletModel& model) {
  v1::PalletModel proto;
  proto.set_name(model.name());
  proto.set_symmetric_half_turn(model.symmetric_half_turn());
  for (const PalletBlock& b : model.blocks()) {
    v1::PalletBlock* block = proto.add_blocks();
    block->set_x(b.x);
    block->set_y(b.y);
    block->set_depth(b.depth);
    block->set_width(b.width);
  }
  for (const EntryFace face : model.entry_faces())
    proto.add_entry_faces(std::string(EntryFaceName(face)));
  return proto;
}

bool IsUnknownModelName(const std::string& name_or_path, const std::string& base_directory) {
  if (name_or_path.empty() || IsBuiltinName(name_or_path) || LooksLikePath(name_or_path))
    return false;
  std::filesystem::path path(name_or_path);
  if (path.is_relative() && !base_directory.empty()) path = base_directory / path;
  std::error_code error;
  return !std::filesystem::exists(path, error);
}

StatusOr<PalletModel> ResolveModel(const std::string& name_or_path,
                                   const std::string& base_directory) {
  if (name_or_path.empty())
    return Status::InvalidArgument("empty model name (built-in models: " + BuiltinNameList() +
                                   "; or give a model file path)");
  if (IsBuiltinName(name_or_path)) return BuiltinModel(name_or_path);
  std::filesystem::path path(name_or_path);
  if (path.is_relative() && !base_directory.empty()) path = base_directory / path;
  std::error_code error;
  if (!LooksLikePath(name_or_path) && !std::filesystem::exists(path, error))
    return Status::NotFound("unknown pallet model '" + name_or_path + "' (built-in models: " +
                            BuiltinNameList() + "; or give a model file path)");
  v1::PalletModel proto;
  if (Status s = ReadJsonFile(path.string(), &proto); !s.ok()) {
    if (s.code() == StatusCode::kNotFound)
      return Status::NotFound("model file " + s.message() +
                              " (built-in models: " + BuiltinNameList() + ")");
    return s;
  }
  StatusOr<PalletModel> model = ModelFromProto(proto);
  if (!model.ok()) return model.status().WithContext(path.string());
  return model;
}

}  // namespace palletdock
