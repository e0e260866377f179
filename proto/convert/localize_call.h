#ifndef PALLETDOCK_PROTO_CONVERT_LOCALIZE_CALL_H_
#define PALLETDOCK_PROTO_CONVERT_LOCALIZE_CALL_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "core/common/status.h"
#include "core/localize/localizer.h"
#include "core/model/pallet_model.h"
#include "core/vision/camera_calibration.h"
#include "core/vision/colour_model.h"
#include "core/vision/colour_point_filter.h"
#include "palletdock/v1/palletdock_service.pb.h"
#include "proto/convert/call_model.h"
#include "proto/convert/image_decoding.h"
#include "proto/convert/scan_limits.h"

namespace palletdock {

// What one Localize call may send (a server's limits.*).
struct LocalizeCallLimits {
  int64_t max_message_bytes = 0;
  int max_monte_carlo_samples = 0;
  ScanLimits scans;
  ClientModelLimits model;
  ImageLimits image;
};

// What a call's unset fields take (a server's configuration).
struct LocalizeCallDefaults {
  LocalizerOptions localizer;
  ColourModel colour_model;
  const SiteModels* site_models = nullptr;  // none when null
};

// A Localize call translated and checked: what the localizer needs.
struct LocalizeJob {
  explicit LocalizeJob(ValidatedLocalizeRequest checked) : request(std::move(checked)) {}

  ValidatedLocalizeRequest request;
  std::shared_ptr<const PalletModel> model;
  std::string model_name;
  bool client_model = false;  // from model_definition
  // The call's options (seed, range_sigma, monte_carlo_samples over the
  // defaults), checked: options_status() is ok.
  Localizer localizer{LocalizerOptions{}};
  // The colour filter when the call sent an image: the localization then
  // runs through LocalizeWithVision. Made from the parts below on the pool
  // thread the call runs on (a server's PrepareVision): decoding a large
  // image takes as long as a large search.
  std::shared_ptr<const ColourPointFilter> vision_filter;
  std::shared_ptr<const v1::Image> image;  // checked, not decoded yet
  std::optional<CameraCalibration> calibration;
  ColourModel colour_model;
  ImageLimits image_limits;
  int64_t image_pixels = 0;  // width x height, from the image's header
};

// The one check of a Localize call, where it enters: every field translated
// and checked against `limits`, in two passes. First the message: its size,
// the scan and beam counts, the call's options, the request's and the
// camera's fields as the proto gives them; then their values in core's
// terms: the model (built-in, site or the call's own), the request
// (ValidatedLocalizeRequest) and the localizer's options. What runs on the
// job checks none of it again. Errors are InvalidArgument (NotFound for an
// unknown model file) naming the field from the call's root
// ("request.scans[1].ranges: ...", "model_definition.blocks[0].width: ...").
StatusOr<LocalizeJob> LocalizeJobFromCall(const v1::LocalizeCall& call,
                                          const LocalizeCallLimits& limits,
                                          const LocalizeCallDefaults& defaults);

}  // namespace palletdock

#endif  // PALLETDOCK_PROTO_CONVERT_LOCALIZE_CALL_H_
