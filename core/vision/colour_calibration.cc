#include "core/vision/colour_calibration.h"

#include <Eigen/Dense>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/common/option_checks.h"

namespace palletdock {
namespace {

// The convex hull of a box's eight corners (LIDAR frame, footprint
// `corners` between heights z0 and z1) filled with `value`, unless a corner
// is behind the camera or far outside the image.
void FillBox(const CameraCalibration& calibration, const std::vector<Eigen::Vector2d>& corners,
             double z0, double z1, std::uint8_t value, cv::Mat* mask) {
  std::vector<Eigen::Vector3d> points;
  for (const Eigen::Vector2d& c : corners) {
    points.emplace_back(c.x(), c.y(), z0);
    points.emplace_back(c.x(), c.y(), z1);
  }
  std::vector<Eigen::Vector2d> pixels;
  std::vector<bool> in_front;
  ProjectLidarPoints(calibration, points, &pixels, &in_front);
  const double margin_x = 0.25 * calibration.image_width,
               margin_y = 0.25 * calibration.image_height;
  std::vector<cv::Point> polygon;
  for (size_t i = 0; i < pixels.size(); ++i) {
    if (!in_front[i] || pixels[i].x() < -margin_x ||
        pixels[i].x() > calibration.image_width + margin_x || pixels[i].y() < -margin_y ||
        pixels[i].y() > calibration.image_height + margin_y)
      return;
    polygon.emplace_back(static_cast<int>(std::lround(pixels[i].x())),
                         static_cast<int>(std::lround(pixels[i].y())));
  }
  std::vector<cv::Point> hull;
  cv::convexHull(polygon, hull);
  cv::fillConvexPoly(*mask, hull, cv::Scalar(value));
}

std::vector<Eigen::Vector2d> Footprint(const Pose2d& pose, double x0, double x1, double y0,
                                       double y1) {
  return {pose.Transform({x0, y0}), pose.Transform({x1, y0}), pose.Transform({x1, y1}),
          pose.Transform({x0, y1})};
}

}  // namespace

bool PalletMaskOptions::IsValid(std::string* error) const {
  for (double v : {block_below, block_above, pallet_below, pallet_above}) {
    if (!(std::isfinite(v) && v >= 0.0 && v <= 5.0))
      return OptionError(
          error, "block_below, block_above, pallet_below, pallet_above: must be in [0, 5] m");
  }
  if (block_below > pallet_below || block_above > pallet_above)
    return OptionError(error,
                       "block_below, block_above: must not exceed pallet_below, pallet_above");
  if (ignore_band_pixels < 0 || ignore_band_pixels > 100)
    return OptionError(error, "ignore_band_pixels: must be in [0, 100]");
  return true;
}

bool ColourCalibrationOptions::IsValid(std::string* error) const {
  if (!(std::isfinite(min_match_ratio) && min_match_ratio >= 0.0 && min_match_ratio <= 1.0))
    return OptionError(error, "min_match_ratio: must be in [0, 1]");
  if (!(std::isfinite(max_position_sigma) && max_position_sigma > 0.0))
    return OptionError(error, "max_position_sigma: must be positive (metres)");
  if (!mask.IsValid(error)) return false;
  return learning.IsValid(error);
}

cv::Mat BlockMask(const CameraCalibration& calibration, const PalletModel& model,
                  const Pose2d& pose, double below, double above) {
  cv::Mat mask(calibration.image_height, calibration.image_width, CV_8UC1, cv::Scalar(0));
  for (const PalletBlock& b : model.blocks()) {
    FillBox(calibration,
            Footprint(pose, b.x - 0.5 * b.depth, b.x + 0.5 * b.depth, b.y - 0.5 * b.width,
                      b.y + 0.5 * b.width),
            -below, above, 255, &mask);
  }
  return mask;
}

cv::Mat PalletMask(const CameraCalibration& calibration, const PalletModel& model,
                   const Pose2d& pose, const PalletMaskOptions& options) {
  cv::Mat mask(calibration.image_height, calibration.image_width, CV_8UC1,
               cv::Scalar(kMaskBackground));
  FillBox(calibration, Footprint(pose, model.min_x(), model.max_x(), model.min_y(), model.max_y()),
          -options.pallet_below, options.pallet_above, kMaskIgnore, &mask);
  if (options.ignore_band_pixels > 0) {
    const int r = options.ignore_band_pixels;
    cv::Mat ignore = mask == kMaskIgnore;
    cv::dilate(ignore, ignore,
               cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1)));
    mask.setTo(kMaskIgnore, ignore);
  }
  mask.setTo(kMaskPallet,
             BlockMask(calibration, model, pose, options.block_below, options.block_above));
  return mask;
}

StatusOr<ColourCalibrationSummary> CalibrateColour(
    const Localizer& localizer, const CameraCalibration& calibration, const PalletModel& model,
    const std::vector<ColourCalibrationSample>& samples, const ColourCalibrationOptions& options) {
  if (std::string error; !options.IsValid(&error)) return Status::InvalidArgument(error);
  if (Status s = calibration.Validate(); !s.ok()) return s.WithContext("calibration");
  if (samples.empty()) return Status::InvalidArgument("no requests with images given");
  ColourCalibrationSummary summary;
  std::vector<cv::Mat> images, masks;
  for (const ColourCalibrationSample& sample : samples) {
    if (sample.image.empty() || sample.image.type() != CV_8UC3)
      return Status::InvalidArgument(sample.name + ": image: must be an 8-bit colour image");
    if (sample.image.cols != calibration.image_width ||
        sample.image.rows != calibration.image_height)
      return Status::InvalidArgument(
          sample.name + ": image: " + std::to_string(sample.image.cols) + "x" +
          std::to_string(sample.image.rows) + " does not match the calibration's " +
          std::to_string(calibration.image_width) + "x" + std::to_string(calibration.image_height));
    LocalizeRequest request = sample.request;
    request.point_filter = nullptr;
    const StatusOr<LocalizeResult> result = localizer.Localize(request, model);
    if (!result.ok()) return result.status().WithContext(sample.name);
    std::string why;
    if (!result->accepted || result->pallets.empty()) {
      why = "not accepted (" + result->reason + ")";
    } else {
      const LocalizedPallet& best = result->pallets.front();
      const double sigma = std::sqrt(std::max(
          0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(best.covariance.topLeftCorner<2, 2>())
                   .eigenvalues()
                   .maxCoeff()));
      if (best.match_ratio < options.min_match_ratio)
        why = "match ratio " + std::to_string(best.match_ratio) + " below " +
              std::to_string(options.min_match_ratio);
      else if (!(sigma <= options.max_position_sigma))
        why = "position sigma " + std::to_string(sigma) + " m above " +
              std::to_string(options.max_position_sigma);
      else {
        cv::Mat mask = PalletMask(calibration, model, best.pose, options.mask);
        const long pallet = cv::countNonZero(mask == kMaskPallet);
        if (pallet < 50) {
          why = "the fitted pallet covers only " + std::to_string(pallet) + " pixels";
        } else {
          summary.pallet_pixels += pallet;
          summary.background_pixels += cv::countNonZero(mask == kMaskBackground);
          images.push_back(sample.image);
          masks.push_back(std::move(mask));
          ++summary.images_used;
        }
      }
    }
    if (!why.empty()) summary.skipped.push_back(sample.name + ": " + why);
  }
  if (images.empty()) {
    std::string reasons;
    for (const std::string& s : summary.skipped) reasons += "\n  " + s;
    return Status::InvalidArgument("no request was localized with confidence:" + reasons);
  }
  StatusOr<ColourModel> learned = LearnColourModel(images, masks, options.learning);
  if (!learned.ok()) return learned.status();
  summary.model = std::move(learned).value();
  return summary;
}

}  // namespace palletdock
