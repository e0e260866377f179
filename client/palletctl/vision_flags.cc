#include "client/palletctl/vision_flags.h"

#include "server/adapters/colour_model_adapter.h"

namespace palletdock::palletctl {

Flag ColourModelFlag() {
  return {"colour-model", "FILE",
          "the pallets' colours for the filter (JSON, docs/formats.md; palletctl calibrate colour "
          "writes one). When the filter misleads, the answer is LIDAR alone's (vision: fallback "
          "in the result)",
          "the shipped model"};
}

StatusOr<ColourModel> ColourModelFromFlags(const CommandLine& flags) {
  const std::optional<std::string> path = flags.Value("colour-model");
  if (!path) return DefaultPalletColourModel();
  StatusOr<ColourModel> model = ReadColourModelFile(*path);
  if (!model.ok()) return model.status().WithContext("--colour-model");
  return model;
}

std::string VisionNote(const LocalizeResult& result) {
  const LocalizeDiagnostics& d = result.diagnostics;
  if (d.filter_use == FilterUse::kFallback) return "vision fallback: " + d.filter_fallback_reason;
  if (d.filter_use == FilterUse::kApplied)
    return "vision applied, removed " + std::to_string(d.points_removed_by_filter) + " points";
  return "vision off";
}

FilterUse FilterUseFromName(const std::string& name) {
  if (name == "applied") return FilterUse::kApplied;
  if (name == "fallback") return FilterUse::kFallback;
  return FilterUse::kOff;
}

}  // namespace palletdock::palletctl
