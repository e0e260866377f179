#ifndef PALLETDOCK_CORE_LOCALIZE_SITE_MODEL_FIT_H_
#define PALLETDOCK_CORE_LOCALIZE_SITE_MODEL_FIT_H_

#include <functional>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/localize/localizer.h"
#include "core/model/model_deviation.h"
#include "core/model/pallet_model.h"

namespace palletdock {

struct SiteModelFitOptions {
  // Rounds of localize-all-then-update; each starts from the last round's model.
  int rounds = 2;
  // Fewer requests with an accepted pallet than this is not enough to tell a
  // site's pallets from one odd scan.
  int min_requests = 3;
};

struct SiteModelFit {
  PalletModel model;         // the base model with `deviation` applied
  ModelDeviation deviation;  // relative to the base model
  int requests = 0;          // requests given
  int accepted_before = 0;   // with a pallet accepted on the base model
  int accepted_after = 0;    // with a pallet accepted on the fitted model
};

// Estimates the real block layout of a site's pallets from requests that
// each have one in view: every request is localized (with its prior if it
// has one, else by detection), and the median of the accepted pallets'
// deviations from the model becomes the new model; repeated for
// options.rounds. A site whose pallets' rows stand deeper than the drawing
// (as on real EUR pallets) then gets a model whose acceptance test no longer
// spends its tolerance on that. `progress`, when given, is told after each
// request (round, index). Errors: FailedPrecondition when fewer than
// options.min_requests requests had a pallet accepted; a request's own
// invalid input as InvalidArgument naming its index.
StatusOr<SiteModelFit> FitSiteModel(const Localizer& localizer,
                                    const std::vector<LocalizeRequest>& requests,
                                    const PalletModel& base, const std::string& name,
                                    const SiteModelFitOptions& options = {},
                                    const std::function<void(int, int)>& progress = nullptr);

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_LOCALIZE_SITE_MODEL_FIT_H_
