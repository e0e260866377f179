#ifndef PALLETDOCK_CLIENT_PALLETCTL_LOCALIZE_PLOT_H_
#define PALLETDOCK_CLIENT_PALLETCTL_LOCALIZE_PLOT_H_

#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/localize/localizer.h"
#include "core/model/pallet_model.h"

namespace palletdock::palletctl {

// Draws one localization as a PNG: the averaged scan points, the fitted
// model's outline (or, when nothing was accepted, the best rejected
// candidate's), the ray-cast test's simulated points matched and unmatched,
// the covariance ellipse, the prior with its search window, and the verdict.
// The simulated points are recomputed here from the request and the pose,
// so a result from a server draws as one from the local localizer.
// Errors: the request's scans cannot be averaged, or the file cannot be written.
Status WriteLocalizePlot(const std::string& png_path, const std::string& title,
                         const LocalizeRequest& request, const PalletModel& model,
                         const LocalizeResult& result, const LocalizerOptions& options);

// A grid label in metres, two decimals, zero never "-0.00".
std::string AxisLabel(double metres);

// `text` in lines no wider than `max_width` pixels in OpenCV's simplex font
// at `font_scale`, broken at spaces (a word wider than that stands alone).
std::vector<std::string> WrapText(const std::string& text, double font_scale, int max_width);

}  // namespace palletdock::palletctl

#endif  // PALLETDOCK_CLIENT_PALLETCTL_LOCALIZE_PLOT_H_
