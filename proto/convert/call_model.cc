#include "proto/convert/call_model.h"

#include <cstdio>
#include <utility>

#include "core/common/capped_text.h"
#include "core/localize/localizer.h"
#include "core/model/builtin_models.h"
#include "proto/convert/json_io.h"
#include "proto/convert/model_adapter.h"

namespace palletdock {
StatusOr<std::shared_ptr<const PalletModel>> ClientModel(const v1::PalletModel& model,
                                                         const ClientModelLimits& limits,
                                                         const std::string& field) {
  if (model.name().size() > static_cast<size_t>(limits.max_name_length))
    return Status::InvalidArgument(field + ".name: " + std::to_string(model.name().size()) +
                                   " characters, more than the limit of " +
                                   std::to_string(limits.max_name_length));
  if (model.blocks_size() > limits.max_blocks)
    return Status::InvalidArgument(field + ".blocks: " + std::to_string(model.blocks_size()) +
                                   " blocks, more than the limit of " +
                                   std::to_string(limits.max_blocks) +
                                   " (limits.max_model_blocks)");
  StatusOr<PalletModel> built = ModelFromProto(model);
  if (!built.ok()) return built.status().WithPrefix(field + ".");
  char extent[96];
  std::snprintf(extent, sizeof(extent), "%.3f x %.3f m", built->Depth(), built->Width());
  char limit[32];
  std::snprintf(limit, sizeof(limit), "%g", limits.max_extent);
  if (built->Depth() > limits.max_extent || built->Width() > limits.max_extent)
    return Status::InvalidArgument(field + ".blocks: the model spans " + extent +
                                   ", more than the limit of " + limit +
                                   " m (limits.max_model_extent)");
  const size_t field_bytes = DistanceFieldBytes(*built);
  if (field_bytes > static_cast<size_t>(limits.max_distance_field_bytes))
    return Status::InvalidArgument(field + ".blocks: the model's distance field needs " +
                                   std::to_string(field_bytes) + " bytes, more than the limit of " +
                                   std::to_string(limits.max_distance_field_bytes) +
                                   " (limits.max_distance_field_bytes)");
  return std::make_shared<const PalletModel>(std::move(built).value());
}

Status AddSiteModel(const std::string& path, SiteModels* models) {
  v1::PalletModel proto;
  if (Status s = ReadJsonFile(path, &proto); !s.ok()) return s;
  StatusOr<PalletModel> model = ModelFromProto(proto);
  if (!model.ok()) return model.status().WithContext(path);
  const std::string name = model->name();
  if (BuiltinModel(name).ok())
    return Status::InvalidArgument(path + ": name: '" + name +
                                   "' is a built-in model's name; give the site model its own");
  if (models->count(name) != 0)
    return Status::InvalidArgument(path + ": name: '" + name +
                                   "' is already the name of another site model");
  (*models)[name] = std::make_shared<const PalletModel>(std::move(model).value());
  return Status::Ok();
}

StatusOr<CallModel> ModelOfCall(const std::optional<std::string>& name,
                                const v1::PalletModel* definition, const ClientModelLimits& limits,
                                const std::string& name_field, const std::string& definition_field,
                                const SiteModels* site_models) {
  CallModel out;
  if (definition != nullptr) {
    if (name)
      return Status::InvalidArgument(name_field + ": give either " + name_field +
                                     " (a built-in name) or " + definition_field + ", not both");
    StatusOr<std::shared_ptr<const PalletModel>> model =
        ClientModel(*definition, limits, definition_field);
    if (!model.ok()) return model.status();
    out.model = std::move(model).value();
    out.name = out.model->name();
    out.client_model = true;
    return out;
  }
  out.name = name.value_or("euro");
  if (site_models != nullptr) {
    if (const auto site = site_models->find(out.name); site != site_models->end()) {
      out.model = site->second;
      return out;
    }
  }
  StatusOr<PalletModel> model = BuiltinModel(out.name);
  if (!model.ok()) {
    std::string names;
    for (const std::string& n : BuiltinModelNames()) names += (names.empty() ? "" : ", ") + n;
    std::string site_names;
    if (site_models != nullptr) {
      for (const auto& [n, m] : *site_models) site_names += (site_names.empty() ? "" : ", ") + n;
    }
    return Status::InvalidArgument(
        name_field + ": '" + CappedText(out.name, 64) + "' is not a built-in model (" + names +
        ")" +
        (site_names.empty() ? std::string(" and the server has no site models (models.files)")
                            : " nor a site model of this server (" + site_names + ")") +
        "; send other models as " + definition_field);
  }
  out.model = std::make_shared<const PalletModel>(std::move(model).value());
  return out;
}

}  // namespace palletdock
