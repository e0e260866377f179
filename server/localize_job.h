#ifndef PALLETDOCK_SERVER_LOCALIZE_JOB_H_
#define PALLETDOCK_SERVER_LOCALIZE_JOB_H_

#include <memory>
#include <optional>
#include <string>

#include "core/common/status.h"
#include "core/localize/localizer.h"
#include "core/model/pallet_model.h"
#include "core/vision/camera_calibration.h"
#include "core/vision/colour_model.h"
#include "core/vision/colour_point_filter.h"
#include "palletdock/v1/palletdock_service.pb.h"
#include "proto/convert/image_decoding.h"
#include "server/server_options.h"

namespace palletdock::server {

// A Localize call translated and validated: what the localizer needs.
struct LocalizeJob {
  LocalizeRequest request;
  std::shared_ptr<const PalletModel> model;
  std::string model_name;
  bool client_model = false;  // from model_definition
  LocalizerOptions options;
  // The colour filter when the call sent an image: the localization then
  // runs through LocalizeWithVision (request.point_filter stays empty). Made
  // by PrepareVision from the parts below, on the pool thread the call runs
  // on: decoding a large image takes as long as a large search.
  std::shared_ptr<const ColourPointFilter> vision_filter;
  std::shared_ptr<const v1::Image> image;  // checked, not decoded yet
  std::optional<CameraCalibration> calibration;
  ColourModel colour_model;
  ImageLimits image_limits;
  int64_t image_pixels = 0;  // width x height, from the image's header
};

// Every field of the call checked against `limits` and translated; errors are
// InvalidArgument naming the field from
// the call's root ("request.scans[1].ranges: ...", "model_definition.blocks[0].width: ...").
StatusOr<LocalizeJob> PrepareLocalizeJob(const v1::LocalizeCall& call,
                                         const ServerOptions& options);

// Decodes the job's image and makes its colour filter (job->vision_filter);
// nothing for a job without an image. Errors name the field ("image.data:
// not a PNG or JPEG image").
Status PrepareVision(LocalizeJob* job);

// The estimated work of a localization in beam evaluations, known before it
// runs: its beams x (1 + Monte Carlo samples: each sample refines the pose
// again on every beam), plus, for a model whose distance field is not
// cached yet, the field's build (grid cells x model faces, at
// kFaceCellsPerBeam per beam evaluation), plus the image's decoding and
// filtering (its pixels, at kPixelsPerBeam per beam evaluation). Above
// expensive_lane.work_units the call goes to the work pool's expensive lane.
double LocalizeWorkUnits(const LocalizeJob& job);

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_LOCALIZE_JOB_H_
