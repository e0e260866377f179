#include "core/vision/colour_point_filter.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <opencv2/imgproc.hpp>

#include "core/common/option_checks.h"
#include "core/vision/colour_calibration.h"

namespace palletdock {
namespace {

bool InImage(const Eigen::Vector2d& p, int width, int height) {
  return p.x() >= 0.0 && p.y() >= 0.0 && p.x() < width && p.y() < height;
}

cv::Mat Ellipse(int radius) {
  return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * radius + 1, 2 * radius + 1));
}

// Chauvenet's criterion on the pixels' distances to their centroid: clears
// in `mask` the pixels of `pixels` whose distance is so far from the mean
// distance that fewer than `criterion` such pixels are expected among them.
int ApplyChauvenet(const std::vector<cv::Point>& pixels, double criterion, cv::Mat* mask) {
  const size_t n = pixels.size();
  if (n < 3) return 0;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (const cv::Point& p : pixels) centroid += Eigen::Vector2d(p.x, p.y);
  centroid /= static_cast<double>(n);
  std::vector<double> d(n);
  double mean = 0.0;
  for (size_t i = 0; i < n; ++i) {
    d[i] = (Eigen::Vector2d(pixels[i].x, pixels[i].y) - centroid).norm();
    mean += d[i];
  }
  mean /= static_cast<double>(n);
  double var = 0.0;
  for (double x : d) var += (x - mean) * (x - mean);
  const double sigma = std::sqrt(var / static_cast<double>(n - 1));
  if (!(sigma > 0.0)) return 0;
  int removed = 0;
  for (size_t i = 0; i < n; ++i) {
    const double expected = n * std::erfc(std::abs(d[i] - mean) / (sigma * std::sqrt(2.0)));
    if (expected < criterion) {
      mask->at<std::uint8_t>(pixels[i]) = 0;
      ++removed;
    }
  }
  return removed;
}

// Returns nearer than the regions' median ranges by this much count as an
// occluder in front of them.
constexpr double kOccluderMargin = 0.05;

double MedianRange(const std::vector<size_t>& members, const std::vector<Eigen::Vector3d>& world) {
  std::vector<double> r;
  for (size_t k : members) r.push_back(world[k].head<2>().norm());
  std::nth_element(r.begin(), r.begin() + r.size() / 2, r.end());
  return r[r.size() / 2];
}

// Whether the points strictly between two regions' facing ends (in beam
// order; `world` indices are in beam order) exist and all lie nearer to the
// sensor than both regions (their median ranges: a region's end point may
// itself be the occluder's, its colour window touching the wood).
bool OccludedGap(const std::vector<size_t>& a, const std::vector<size_t>& b,
                 const std::vector<Eigen::Vector3d>& world) {
  const auto [a_lo, a_hi] = std::minmax_element(a.begin(), a.end());
  const auto [b_lo, b_hi] = std::minmax_element(b.begin(), b.end());
  size_t first, last;
  if (*a_hi < *b_lo) {
    first = *a_hi;
    last = *b_lo;
  } else if (*b_hi < *a_lo) {
    first = *b_hi;
    last = *a_lo;
  } else {
    return false;
  }
  if (last <= first + 1) return false;
  const double limit = std::min(MedianRange(a, world), MedianRange(b, world)) - kOccluderMargin;
  for (size_t k = first + 1; k < last; ++k) {
    if (world[k].head<2>().norm() >= limit) return false;
  }
  return true;
}

}  // namespace

bool ColourFilterOptions::IsValid(std::string* error) const {
  if (colour_window < 0 || colour_window > 20)
    return OptionError(error, "colour_window: must be in [0, 20]");
  if (!(std::isfinite(roi_below) && roi_below >= 0.0 && roi_below <= 5.0))
    return OptionError(error, "roi_below: must be in [0, 5] metres");
  if (!(std::isfinite(roi_above) && roi_above >= 0.0 && roi_above <= 5.0))
    return OptionError(error, "roi_above: must be in [0, 5] metres");
  if (roi_padding < 0 || roi_padding > 1000)
    return OptionError(error, "roi_padding: must be in [0, 1000]");
  if (opening_radius < 0 || opening_radius > 20)
    return OptionError(error, "opening_radius: must be in [0, 20]");
  if (closing_radius < 0 || closing_radius > 20)
    return OptionError(error, "closing_radius: must be in [0, 20]");
  if (min_region_pixels < 1) return OptionError(error, "min_region_pixels: must be >= 1");
  if (min_region_points < 1) return OptionError(error, "min_region_points: must be >= 1");
  if (!(std::isfinite(chauvenet_criterion) && chauvenet_criterion > 0.0 &&
        chauvenet_criterion < 1.0))
    return OptionError(error, "chauvenet_criterion: must be in (0, 1)");
  if (!(std::isfinite(margin_pixels) && margin_pixels >= 0.0 && margin_pixels <= 100.0))
    return OptionError(error, "margin_pixels: must be in [0, 100]");
  if (!(std::isfinite(margin_sigmas) && margin_sigmas >= 0.0 && margin_sigmas <= 10.0))
    return OptionError(error, "margin_sigmas: must be in [0, 10]");
  return true;
}

StatusOr<std::shared_ptr<ColourPointFilter>> ColourPointFilter::Create(
    const CameraCalibration& calibration, const cv::Mat& image, const ColourModel& colour,
    const ColourFilterOptions& options, const PalletModel& model,
    const std::optional<Pose2d>& prior, const SearchWindow& search) {
  if (Status s = calibration.Validate(); !s.ok()) return s.WithContext("calibration");
  if (Status s = colour.Validate(); !s.ok()) return s.WithContext("colour_model");
  if (std::string error; !options.IsValid(&error)) return Status::InvalidArgument(error);
  if (image.empty() || image.type() != CV_8UC3)
    return Status::InvalidArgument("image: must be an 8-bit colour image");
  if (image.cols != calibration.image_width || image.rows != calibration.image_height)
    return Status::InvalidArgument(
        "image: " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
        " does not match the calibration's " + std::to_string(calibration.image_width) + "x" +
        std::to_string(calibration.image_height));
  std::shared_ptr<ColourPointFilter> filter(new ColourPointFilter());
  filter->calibration_ = calibration;
  filter->image_ = image;
  filter->gains_ = colour.white_balance ? GreyWorldGains(image) : cv::Scalar(1, 1, 1);
  filter->colour_ = colour;
  filter->options_ = options;
  // The localizer's own search region (localizer.cc crops to it).
  filter->region_radius_ = search.radius + model.BoundingRadius();
  filter->half_diagonal_ = 0.5 * std::hypot(model.Depth(), model.Width());
  filter->prior_ = prior;
  return filter;
}

double ColourPointFilter::PalletColouredShare(const PalletModel& model, const Pose2d& pose) const {
  const cv::Mat blocks = BlockMask(calibration_, model, pose, 0.02, 0.02);
  const cv::Rect box = cv::boundingRect(blocks);
  if (box.empty()) return -1.0;
  cv::Mat coloured;
  ClassifyPixels(BalancedLab(image_(box), gains_), colour_, &coloured);
  const int total = cv::countNonZero(blocks(box));
  if (total == 0) return -1.0;
  return static_cast<double>(cv::countNonZero(coloured & blocks(box))) / total;
}

StatusOr<std::vector<bool>> ColourPointFilter::KeepBeams(const AveragedScan& scan) const {
  StatusOr<FusionReport> report = Fuse(scan);
  if (!report.ok()) return report.status();
  return std::move(report->keep);
}

StatusOr<FusionReport> ColourPointFilter::Fuse(const AveragedScan& scan) const {
  const int n = scan.geometry.beam_count;
  if (n <= 0 || static_cast<int>(scan.ranges.size()) != n ||
      static_cast<int>(scan.return_count.size()) != n)
    return Status::InvalidArgument("scan: ranges and return counts must match the beam count");
  FusionReport report;
  report.keep.assign(n, true);
  const int width = calibration_.image_width, height = calibration_.image_height;

  // Laser points taking part, with their ends of the vertical ROI strip.
  std::vector<Eigen::Vector3d> world;
  std::vector<int> beams;
  for (int i = 0; i < n; ++i) {
    if (!scan.IsReturn(i)) continue;
    const double a = scan.geometry.BeamAngle(i);
    const Eigen::Vector2d p = scan.ranges[i] * Eigen::Vector2d(std::cos(a), std::sin(a));
    FusedPoint fp;
    fp.beam = i;
    report.points.push_back(fp);
    if (prior_ && (p - prior_->Translation()).norm() > region_radius_) continue;
    beams.push_back(static_cast<int>(report.points.size()) - 1);
    world.emplace_back(p.x(), p.y(), 0.0);
  }
  const size_t m = world.size();
  report.points_in_region = static_cast<int>(m);
  std::vector<Eigen::Vector3d> strip_ends;
  for (const Eigen::Vector3d& p : world) {
    strip_ends.emplace_back(p.x(), p.y(), -options_.roi_below);
    strip_ends.emplace_back(p.x(), p.y(), options_.roi_above);
  }
  std::vector<Eigen::Vector2d> pixels, end_pixels;
  std::vector<bool> in_front, end_in_front;
  std::vector<Eigen::Matrix<double, 2, 6>> jacobians;
  const bool with_covariance = calibration_.extrinsic_covariance.has_value();
  ProjectLidarPoints(calibration_, world, &pixels, &in_front,
                     with_covariance ? &jacobians : nullptr);
  ProjectLidarPoints(calibration_, strip_ends, &end_pixels, &end_in_front);

  int x0 = width, y0 = height, x1 = -1, y1 = -1;
  std::vector<bool> visible(m, false);
  for (size_t k = 0; k < m; ++k) {
    FusedPoint& fp = report.points[beams[k]];
    fp.pixel = pixels[k];
    visible[k] = in_front[k] && InImage(pixels[k], width, height);
    fp.in_image = visible[k];
    if (!visible[k]) continue;
    for (const Eigen::Vector2d& q : {pixels[k], end_pixels[2 * k], end_pixels[2 * k + 1]}) {
      x0 = std::min(x0, static_cast<int>(std::floor(q.x())));
      y0 = std::min(y0, static_cast<int>(std::floor(q.y())));
      x1 = std::max(x1, static_cast<int>(std::ceil(q.x())));
      y1 = std::max(y1, static_cast<int>(std::ceil(q.y())));
    }
  }
  if (x1 < 0) {
    report.abstained = true;
    return report;
  }
  const int pad = options_.roi_padding;
  const cv::Rect roi =
      cv::Rect(cv::Point(x0 - pad, y0 - pad), cv::Point(x1 + pad + 1, y1 + pad + 1)) &
      cv::Rect(0, 0, width, height);
  report.roi = roi;

  // Colour mask, morphology, connected regions.
  const cv::Mat lab = BalancedLab(image_(roi), gains_);
  cv::Mat mask;
  ClassifyPixels(lab, colour_, &mask);
  if (options_.opening_radius > 0)
    cv::morphologyEx(mask, mask, cv::MORPH_OPEN, Ellipse(options_.opening_radius));
  if (options_.closing_radius > 0)
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, Ellipse(options_.closing_radius));
  cv::Mat labels, stats, centroids;
  const int count = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);

  // Each visible point's colour and region.
  std::map<int, std::vector<size_t>> region_points;
  const int w = options_.colour_window;
  for (size_t k = 0; k < m; ++k) {
    if (!visible[k]) continue;
    FusedPoint& fp = report.points[beams[k]];
    const int u = static_cast<int>(fp.pixel.x()) - roi.x,
              v = static_cast<int>(fp.pixel.y()) - roi.y;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int samples = 0;
    std::map<int, int> votes;
    for (int dv = -w; dv <= w; ++dv) {
      for (int du = -w; du <= w; ++du) {
        const int uu = u + du, vv = v + dv;
        if (uu < 0 || vv < 0 || uu >= roi.width || vv >= roi.height) continue;
        const cv::Vec3b& p = lab.at<cv::Vec3b>(vv, uu);
        sum += Eigen::Vector3d(p[0], p[1], p[2]);
        ++samples;
        const int label = labels.at<int>(vv, uu);
        if (label > 0 && stats.at<int>(label, cv::CC_STAT_AREA) >= options_.min_region_pixels)
          ++votes[label];
      }
    }
    if (samples > 0) {
      fp.lab = sum / samples;
      fp.colour_distance = ColourDistance(colour_, fp.lab);
    }
    int best = 0, best_votes = 0;
    for (const auto& [label, c] : votes) {
      if (c > best_votes) {
        best = label;
        best_votes = c;
      }
    }
    fp.region = best;
    if (best > 0) region_points[best].push_back(k);
  }
  for (int label = 1; label < count; ++label) {
    if (stats.at<int>(label, cv::CC_STAT_AREA) >= options_.min_region_pixels) ++report.regions;
  }

  // The pallet's region: with a prior, the one whose laser points come
  // nearest to the prior's position (the front-face centre, which the
  // scanner sees); detecting, every region that laser points fall on.
  std::vector<int> selected;
  double best_distance = std::numeric_limits<double>::infinity();
  for (const auto& [label, members] : region_points) {
    if (static_cast<int>(members.size()) < options_.min_region_points) continue;
    if (!prior_) {
      selected.push_back(label);
      continue;
    }
    double distance = std::numeric_limits<double>::infinity();
    for (size_t k : members)
      distance = std::min(distance, (world[k].head<2>() - prior_->Translation()).norm());
    if (distance < best_distance) {
      best_distance = distance;
      selected.assign(1, label);
    }
  }
  if (selected.empty()) {
    report.abstained = true;
    return report;
  }
  // Something nearer the camera (a pipe, a box) can cut the pallet's image
  // in two. A region joins the selection when the beams between it and a
  // selected region all return nearer than both, i.e. the gap between them
  // is an occluder, not floor or background seen between two objects.
  if (prior_) {
    for (bool grown = true; grown;) {
      grown = false;
      for (const auto& [label, members] : region_points) {
        if (static_cast<int>(members.size()) < options_.min_region_points ||
            std::find(selected.begin(), selected.end(), label) != selected.end())
          continue;
        for (int chosen : std::vector<int>(selected)) {
          if (OccludedGap(region_points[chosen], members, world)) {
            selected.push_back(label);
            grown = true;
            break;
          }
        }
      }
    }
  }
  report.selected_regions = selected;

  // Chauvenet within each selected region, then the remaining pixels.
  cv::Mat kept(roi.size(), CV_8UC1, cv::Scalar(0));
  std::map<int, std::vector<cv::Point>> region_pixels;
  for (int v = 0; v < roi.height; ++v) {
    const int* row = labels.ptr<int>(v);
    for (int u = 0; u < roi.width; ++u) {
      if (row[u] > 0 && std::find(selected.begin(), selected.end(), row[u]) != selected.end()) {
        region_pixels[row[u]].emplace_back(u, v);
        kept.at<std::uint8_t>(v, u) = 255;
      }
    }
  }
  for (const auto& [label, members] : region_pixels) {
    report.pixels_selected += static_cast<int>(members.size());
    report.pixels_removed_by_chauvenet +=
        ApplyChauvenet(members, options_.chauvenet_criterion, &kept);
  }

  // Distance of every ROI pixel to the nearest remaining pallet pixel.
  cv::Mat background = kept == 0;
  cv::Mat distance;
  cv::distanceTransform(background, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  const Eigen::Matrix<double, 6, 6> covariance =
      with_covariance ? *calibration_.extrinsic_covariance : Eigen::Matrix<double, 6, 6>::Zero();
  for (size_t k = 0; k < m; ++k) {
    if (!visible[k]) continue;
    FusedPoint& fp = report.points[beams[k]];
    double sigma = 0.0;
    if (with_covariance) {
      const Eigen::Matrix2d pixel_cov = jacobians[k] * covariance * jacobians[k].transpose();
      sigma = std::sqrt(std::max(
          0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(pixel_cov).eigenvalues().maxCoeff()));
    }
    fp.margin_pixels = options_.margin_pixels + options_.margin_sigmas * sigma;
    const int u = static_cast<int>(fp.pixel.x()) - roi.x,
              v = static_cast<int>(fp.pixel.y()) - roi.y;
    fp.kept = distance.at<float>(v, u) <= fp.margin_pixels;
  }
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  int pallet_points = 0;
  for (size_t k = 0; k < m; ++k) {
    if (!visible[k] || !report.points[beams[k]].kept) continue;
    centre += world[k].head<2>();
    ++pallet_points;
  }
  if (pallet_points > 0) centre /= pallet_points;
  for (size_t k = 0; k < m; ++k) {
    FusedPoint& fp = report.points[beams[k]];
    if (!visible[k] || fp.kept) continue;
    if (options_.keep_occluders && pallet_points > 0) {
      // Does the beam, beyond this return, pass through the disc?
      const Eigen::Vector2d p = world[k].head<2>();
      const Eigen::Vector2d dir = p.normalized();
      const double along = (centre - p).dot(dir);
      const double across2 = (centre - p).squaredNorm() - along * along;
      const double r2 = half_diagonal_ * half_diagonal_;
      if (across2 < r2 && along + std::sqrt(r2 - across2) > 0.0) {
        fp.kept = true;
        ++report.occluders_kept;
        continue;
      }
    }
    report.keep[fp.beam] = false;
    ++report.points_removed;
  }
  return report;
}

}  // namespace palletdock
