#include "core/localize/site_model_fit.h"

#include <algorithm>

namespace palletdock {
namespace {

double Median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

// The pallets the requests show on `model`, or the request's error.
StatusOr<std::vector<ModelDeviation>> Deviations(const Localizer& localizer,
                                                 const std::vector<LocalizeRequest>& requests,
                                                 const PalletModel& model, int round,
                                                 const std::function<void(int, int)>& progress) {
  std::vector<ModelDeviation> found;
  for (size_t i = 0; i < requests.size(); ++i) {
    StatusOr<LocalizeResult> result = localizer.Localize(requests[i], model);
    if (!result.ok()) return result.status().WithContext("request " + std::to_string(i));
    if (result->accepted && !result->pallets.empty())
      found.push_back(result->pallets.front().deviation);
    if (progress) progress(round, static_cast<int>(i));
  }
  return found;
}

}  // namespace

StatusOr<SiteModelFit> FitSiteModel(const Localizer& localizer,
                                    const std::vector<LocalizeRequest>& requests,
                                    const PalletModel& base, const std::string& name,
                                    const SiteModelFitOptions& options,
                                    const std::function<void(int, int)>& progress) {
  if (name.empty()) return Status::InvalidArgument("name: must not be empty");
  StatusOr<PalletModel> renamed =
      PalletModel::Create(name, base.symmetric_half_turn(), base.blocks(), base.entry_faces());
  if (!renamed.ok()) return renamed.status();
  SiteModelFit fit{*renamed, {}, static_cast<int>(requests.size()), 0, 0};
  fit.deviation.row_offsets.assign(BlockRows(base).size(), 0.0);
  for (int round = 0; round < options.rounds; ++round) {
    StatusOr<std::vector<ModelDeviation>> found =
        Deviations(localizer, requests, fit.model, round, progress);
    if (!found.ok()) return found.status();
    if (round == 0) fit.accepted_before = static_cast<int>(found->size());
    if (static_cast<int>(found->size()) < options.min_requests) {
      return Status::FailedPrecondition(
          "only " + std::to_string(found->size()) + " of " + std::to_string(requests.size()) +
          " requests had a pallet accepted on model '" + fit.model.name() + "' (need " +
          std::to_string(options.min_requests) + ")");
    }
    // The deviations are relative to this round's model, whose rows are
    // those of the base model (WithDeviation moves, never merges, rows).
    std::vector<double> scales, sizes;
    for (const ModelDeviation& d : *found) {
      scales.push_back(d.width_scale);
      sizes.push_back(d.block_scale);
    }
    fit.deviation.width_scale = (1.0 + fit.deviation.width_scale) * (1.0 + Median(scales)) - 1.0;
    fit.deviation.block_scale = (1.0 + fit.deviation.block_scale) * (1.0 + Median(sizes)) - 1.0;
    for (size_t r = 0; r < fit.deviation.row_offsets.size(); ++r) {
      std::vector<double> offsets;
      for (const ModelDeviation& d : *found)
        if (r < d.row_offsets.size()) offsets.push_back(d.row_offsets[r]);
      if (!offsets.empty()) fit.deviation.row_offsets[r] += Median(offsets);
    }
    StatusOr<PalletModel> updated = WithDeviation(*renamed, fit.deviation);
    if (!updated.ok()) return updated.status().WithContext("fitted model");
    fit.model = *updated;
  }
  StatusOr<std::vector<ModelDeviation>> final_found =
      Deviations(localizer, requests, fit.model, options.rounds, progress);
  if (!final_found.ok()) return final_found.status();
  fit.accepted_after = static_cast<int>(final_found->size());
  return fit;
}

}  // namespace palletdock
