#ifndef PALLETDOCK_PROTO_CONVERT_MODEL_ADAPTER_H_
#define PALLETDOCK_PROTO_CONVERT_MODEL_ADAPTER_H_

#include <string>

#include "core/common/status.h"
#include "core/model/pallet_model.h"
#include "palletdock/v1/model.pb.h"

namespace palletdock {

// Builds a model through PalletModel::Create. name, symmetric_half_turn and
// every block's x, y, depth, width must be present: symmetry decides which of
// two poses is reported, so it is never assumed. Errors name the field
// ("blocks[2].width: ...").
StatusOr<PalletModel> ModelFromProto(const v1::PalletModel& model);

v1::PalletModel ModelToProto(const PalletModel& model);

// A built-in model by name, else the model JSON file at `name_or_path`; a
// relative path is taken relative to `base_directory` when one is given (a
// request file's directory). NotFound, listing the built-in names, when it is
// neither; errors inside a model file are prefixed with its path.
StatusOr<PalletModel> ResolveModel(const std::string& name_or_path,
                                   const std::string& base_directory = "");

// Whether `name_or_path` is a plain name that ResolveModel cannot resolve:
// not built in, not written as a path (no '/', no .json ending) and no file
// of that name in `base_directory`. Such a name may be a server's site model.
bool IsUnknownModelName(const std::string& name_or_path, const std::string& base_directory = "");

}  // namespace palletdock

#endif  // PALLETDOCK_PROTO_CONVERT_MODEL_ADAPTER_H_
