#ifndef PALLETDOCK_CORE_VISION_COLOUR_POINT_FILTER_H_
#define PALLETDOCK_CORE_VISION_COLOUR_POINT_FILTER_H_

#include <Eigen/Core>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/geometry/pose2d.h"
#include "core/localize/localizer.h"
#include "core/localize/point_filter.h"
#include "core/model/pallet_model.h"
#include "core/scan/scan_averaging.h"
#include "core/vision/camera_calibration.h"
#include "core/vision/colour_model.h"

namespace palletdock {

// The paper's statistical colour filter (docs/method.md).
struct ColourFilterOptions {
  // Each laser point gets the mean colour of the (2 w + 1)^2 pixels around
  // its projection.
  int colour_window = 2;
  // The region of interest spans the projected scan from this far below the
  // scan plane (the floor) to this far above it (the deck top), metres, plus
  // a padding in pixels.
  double roi_below = 0.08;
  double roi_above = 0.12;
  int roi_padding = 8;
  // Radii of the elliptic structuring elements of the morphological opening
  // (removes specks of wood-like noise) and closing (fills the grain); small,
  // so the floor seen between two pallets a few pixels apart stays open.
  int opening_radius = 1;
  int closing_radius = 1;
  // Connected regions smaller than this are noise.
  int min_region_pixels = 40;
  // A region needs this many laser points on it to stand for an object.
  int min_region_points = 3;
  // Chauvenet's criterion: a pixel goes when the expected number of pixels
  // at least as far from the mean distance to the centroid is below this.
  double chauvenet_criterion = 0.5;
  // A laser point is kept when a remaining pixel lies within
  // margin_pixels + margin_sigmas * sigma pixels of its projection, sigma
  // being its projection's standard uncertainty from the calibration's
  // covariance (0 without one).
  double margin_pixels = 2.0;
  double margin_sigmas = 3.0;
  // Keep the returns of other things that stand between the sensor and where
  // the pallet may be (the disc of the pallet's half diagonal about its kept
  // points' centroid). Off by default: the acceptance test takes a removed
  // beam as unknown, not as a no-return, so a box shadowing the pallet's side
  // no longer costs the true pose anything, while this rule also kept the
  // returns of a neighbour beside the pallet (inside the disc) and so let a
  // pose straddling both pass (adjacent pallets, 300 seeded scenes: 98.3 %
  // correct with it, 98.7 % without; boxes beside: 99.7 % and 100 %).
  bool keep_occluders = false;
  // Checks every field; the message names the first bad one.
  bool IsValid(std::string* error) const;
};

// What the filter saw at one returned beam.
struct FusedPoint {
  int beam = 0;
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  bool in_image = false;
  // Mean Lab colour (OpenCV 8-bit scale) around the pixel and its
  // Mahalanobis distance from the pallet colour; set when in_image.
  Eigen::Vector3d lab = Eigen::Vector3d::Zero();
  double colour_distance = 0.0;
  double margin_pixels = 0.0;
  int region = 0;  // connected region under the point, 0 for none
  bool kept = true;
};

struct FusionReport {
  std::vector<bool> keep;          // per beam, as PointFilter::KeepBeams
  std::vector<FusedPoint> points;  // returned beams only
  // Returns inside the search region (those the filter decides on).
  int points_in_region = 0;
  cv::Rect roi;                    // empty when no point projects into the image
  int regions = 0;                 // connected regions of pallet colour
  std::vector<int> selected_regions;
  int pixels_selected = 0;
  int pixels_removed_by_chauvenet = 0;
  int points_removed = 0;
  int occluders_kept = 0;  // see ColourFilterOptions::keep_occluders
  // True when the filter found no pallet-coloured region with laser points
  // and so kept every beam (no evidence either way).
  bool abstained = false;
};

// Removes laser returns whose projection does not fall near pallet-coloured
// pixels (the paper's filter): laser points into the image through the calibration; a
// colour mask of the region of interest around the projected scan;
// morphological clean-up; connected regions; the region belonging to the
// prior's pallet (every region with laser points when detecting); Chauvenet's
// criterion on the pixels' distances to the region's centroid (with a prior,
// regions split only by something in front of them count as one); then the
// points within the calibration margin of the remaining pixels are kept.
// Returns that project outside the image or lie outside the search region
// are kept: the camera has nothing to say about them.
class ColourPointFilter : public PointFilter {
 public:
  // `image` is 8-bit BGR of the calibration's size (else InvalidArgument
  // naming "image"). With a prior, the region chosen is the one whose laser
  // points come nearest the prior's position, and only points within the
  // localizer's search region take part.
  static StatusOr<std::shared_ptr<ColourPointFilter>> Create(
      const CameraCalibration& calibration, const cv::Mat& image, const ColourModel& colour,
      const ColourFilterOptions& options, const PalletModel& model,
      const std::optional<Pose2d>& prior, const SearchWindow& search);

  StatusOr<std::vector<bool>> KeepBeams(const AveragedScan& scan) const override;

  // KeepBeams with everything the filter saw.
  StatusOr<FusionReport> Fuse(const AveragedScan& scan) const;

  // Share of the pixels of `model`'s blocks at `pose` (2 cm either side of
  // the scan plane, see BlockMask) that have the pallet's colour; -1 when no
  // block is in view. A pallet found with the filter's help that does not
  // have its colours was found on a colour model that does not know it.
  double PalletColouredShare(const PalletModel& model, const Pose2d& pose) const;

 private:
  // What one Fuse call has worked out so far (colour_point_filter.cc).
  struct FuseState;

  ColourPointFilter() = default;

  // Fuse's steps, in its order. The first two return false when the filter
  // abstains (no laser point in view, no region to select).
  void CollectPoints(const AveragedScan& scan, FuseState* state) const;
  bool ProjectPoints(FuseState* state) const;
  void SegmentColours(FuseState* state) const;
  void AssignRegions(FuseState* state) const;
  bool SelectRegions(FuseState* state) const;
  void KeepPalletPixels(FuseState* state) const;
  void KeepPointsNearPixels(FuseState* state) const;
  void RemoveOffPalletPoints(FuseState* state) const;

  CameraCalibration calibration_;
  cv::Mat image_;
  cv::Scalar gains_;
  ColourModel colour_;
  ColourFilterOptions options_;
  double region_radius_ = 0.0;
  double half_diagonal_ = 0.0;
  std::optional<Pose2d> prior_;
};

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_VISION_COLOUR_POINT_FILTER_H_
