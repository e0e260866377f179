#ifndef PALLETDOCK_PROTO_CONVERT_CALL_MODEL_H_
#define PALLETDOCK_PROTO_CONVERT_CALL_MODEL_H_

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "core/common/status.h"
#include "core/model/pallet_model.h"
#include "palletdock/v1/model.pb.h"

namespace palletdock {

// How large a model a client may send (the server's limits.max_model_*).
struct ClientModelLimits {
  int64_t max_name_length = 0;
  int64_t max_blocks = 0;
  double max_extent = 0.0;  // m, the model's depth and width
  int64_t max_distance_field_bytes = 0;
};

// A client's model (model_definition) within `limits`, checked before any
// work and in order of cost: the name's length and the block count first
// (the overlap check is quadratic in blocks), then the model, its extent and
// the bytes of the distance field a localization would build. `field`
// prefixes messages ("model_definition" gives "model_definition.blocks: ...").
StatusOr<std::shared_ptr<const PalletModel>> ClientModel(const v1::PalletModel& model,
                                                         const ClientModelLimits& limits,
                                                         const std::string& field);

// The server's site models (config key models.files) by their names.
using SiteModels = std::map<std::string, std::shared_ptr<const PalletModel>>;

// Reads the model file at `path` into `models` under the model's name. An
// error names the file and the field; a name that is a built-in model's or
// another site model's is an error too (a call could not tell them apart).
Status AddSiteModel(const std::string& path, SiteModels* models);

// The model a call (Localize, Dock start) localizes with.
struct CallModel {
  std::shared_ptr<const PalletModel> model;
  std::string name;           // the built-in or site model's name, or the client model's own
  bool client_model = false;  // from the definition
};

// The model of a call that names a built-in or site model (`site_models`,
// none when null) in `name_field` (`name`, "euro" when unset) or sends its
// own in `definition_field` (`definition`, null when unset), not both.
// Errors name the field ("start.model: 'eur0' is not a built-in model
// (...)").
StatusOr<CallModel> ModelOfCall(const std::optional<std::string>& name,
                                const v1::PalletModel* definition, const ClientModelLimits& limits,
                                const std::string& name_field, const std::string& definition_field,
                                const SiteModels* site_models = nullptr);

}  // namespace palletdock

#endif  // PALLETDOCK_PROTO_CONVERT_CALL_MODEL_H_
