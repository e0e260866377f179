#ifndef PALLETDOCK_CORE_VISION_COLOUR_CALIBRATION_H_
#define PALLETDOCK_CORE_VISION_COLOUR_CALIBRATION_H_

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/geometry/pose2d.h"
#include "core/localize/localizer.h"
#include "core/model/pallet_model.h"
#include "core/vision/camera_calibration.h"
#include "core/vision/colour_model.h"

namespace palletdock {

// Which heights of a localized pallet count as its pixels.
struct PalletMaskOptions {
  // Block faces from this far below to this far above the scan plane,
  // metres, are labelled pallet: the scan plane cuts the blocks (conventions:
  // the scanner sees them), and a few centimetres either side stay on them
  // whatever the scanner's mounting height within the block.
  double block_below = 0.02;
  double block_above = 0.02;
  // The whole pallet (footprint from this far below to this far above the
  // scan plane: bottom boards, deck) is left out of the background, with a
  // band of `ignore_band_pixels` around it for the pose's and the
  // calibration's errors.
  double pallet_below = 0.10;
  double pallet_above = 0.15;
  int ignore_band_pixels = 6;

  // Checks every field; the message names the first bad one.
  bool IsValid(std::string* error) const;
};

// 255 on the pixels of `model`'s blocks at `pose` (LIDAR frame) from
// `below` under to `above` over the scan plane, 0 elsewhere; blocks not
// wholly in front of the camera and near the image are left out (OpenCV's
// distortion model folds far-off points back into the image).
cv::Mat BlockMask(const CameraCalibration& calibration, const PalletModel& model,
                  const Pose2d& pose, double below, double above);

// A LearnColourModel mask (kMaskPallet, kMaskBackground, kMaskIgnore) of
// the calibration's image size for `model` at `pose` (LIDAR frame): the
// blocks (BlockMask) pallet, the pallet's whole box and a band about it
// ignored, the rest background.
cv::Mat PalletMask(const CameraCalibration& calibration, const PalletModel& model,
                   const Pose2d& pose, const PalletMaskOptions& options = {});

// Learning a site's colour model from its own localizations.
struct ColourCalibrationOptions {
  // A LIDAR-alone localization labels its image only when accepted with at
  // least this match ratio and a position standard deviation (square root
  // of the covariance's largest x-y eigenvalue) of at most this, metres.
  double min_match_ratio = 0.85;
  double max_position_sigma = 0.02;
  PalletMaskOptions mask;
  ColourLearningOptions learning = [] {
    ColourLearningOptions o;
    o.pallet_components = 4;
    o.background_components = 8;
    return o;
  }();

  // Checks every field; the message names the first bad one.
  bool IsValid(std::string* error) const;
};

// One request with the image taken with its scans.
struct ColourCalibrationSample {
  std::string name;  // for messages (the request file)
  LocalizeRequest request;
  cv::Mat image;  // 8-bit BGR, the calibration's size
};

struct ColourCalibrationSummary {
  ColourModel model;
  int images_used = 0;
  long pallet_pixels = 0;      // labelled pallet, over the images used
  long background_pixels = 0;  // labelled background
  // One line per sample left out, naming it and why.
  std::vector<std::string> skipped;
};

// Localizes each sample with LIDAR alone; where the fit is accepted with
// confidence, labels the fitted pallet's pixels (PalletMask) and the rest as
// background; learns the model from those. InvalidArgument naming the sample
// for an image of the wrong size or type; when no sample is usable, an
// InvalidArgument listing why each was left out.
StatusOr<ColourCalibrationSummary> CalibrateColour(
    const Localizer& localizer, const CameraCalibration& calibration, const PalletModel& model,
    const std::vector<ColourCalibrationSample>& samples, const ColourCalibrationOptions& options);

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_VISION_COLOUR_CALIBRATION_H_
