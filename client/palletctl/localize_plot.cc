#include "client/palletctl/localize_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/geometry/angle.h"
#include "core/localize/acceptance_check.h"
#include "core/model/model_deviation.h"
#include "core/model/model_outline.h"
#include "core/scan/scan_averaging.h"
#include "core/scan/scan_points.h"

namespace palletdock::palletctl {
namespace {

constexpr int kSize = 900;          // pixels, the plot's square
constexpr int kHeaderHeight = 82;   // above the plot: the title and up to 3 verdict lines
constexpr int kLegendHeight = 150;  // below the plot: the legend and the ellipse's inset
constexpr int kInsetSize = 140;     // the covariance inset, in the legend band's right end
constexpr int kMaxVerdictLines = 3;

// Every colour its own, so that nothing reads as something else: the
// rejected candidate is red, its unmatched simulated points black crosses.
const cv::Scalar kWhite(255, 255, 255), kGrid(225, 225, 225), kText(40, 40, 40),
    kPoints(150, 150, 150), kAccepted(190, 110, 0), kRejected(30, 30, 210), kMatched(40, 160, 40),
    kUnmatched(0, 0, 0), kPrior(180, 0, 180), kEllipse(0, 140, 255);

// World (LIDAR frame, metres) to pixels: x right, y up.
struct View {
  double min_x, min_y, scale;  // scale in pixels per metre
  cv::Point operator()(const Eigen::Vector2d& p) const {
    return {static_cast<int>(std::lround((p.x() - min_x) * scale)),
            static_cast<int>(std::lround(kSize - (p.y() - min_y) * scale))};
  }
};

View FitView(const std::vector<Eigen::Vector2d>& must_show) {
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (const Eigen::Vector2d& p : must_show) {
    x0 = std::min(x0, p.x());
    x1 = std::max(x1, p.x());
    y0 = std::min(y0, p.y());
    y1 = std::max(y1, p.y());
  }
  const double side = std::max({x1 - x0, y1 - y0, 1.0}) + 0.4;
  const double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1);
  return {cx - 0.5 * side, cy - 0.5 * side, kSize / side};
}

}  // namespace

std::string AxisLabel(double metres) {
  char label[32];
  // A grid line at zero computed as -0.0 (ceil of a small negative) or
  // within rounding of it is labelled 0.00, never -0.00.
  std::snprintf(label, sizeof(label), "%.2f", std::abs(metres) < 0.005 ? 0.0 : metres);
  return label;
}

std::vector<std::string> WrapText(const std::string& text, double font_scale, int max_width) {
  std::vector<std::string> lines;
  std::string line;
  size_t at = 0;
  while (at < text.size()) {
    size_t end = text.find(' ', at);
    if (end == std::string::npos) end = text.size();
    const std::string word = text.substr(at, end - at);
    const std::string longer = line.empty() ? word : line + " " + word;
    int baseline = 0;
    if (!line.empty() &&
        cv::getTextSize(longer, cv::FONT_HERSHEY_SIMPLEX, font_scale, 1, &baseline).width >
            max_width) {
      lines.push_back(line);
      line = word;
    } else {
      line = longer;
    }
    at = end + 1;
  }
  if (!line.empty()) lines.push_back(line);
  return lines;
}

namespace {

void DrawGrid(cv::Mat& image, const View& view) {
  const double side = kSize / view.scale;
  const double step = side > 6.0 ? 1.0 : side > 2.5 ? 0.5 : 0.25;
  for (double x = std::ceil(view.min_x / step) * step; x < view.min_x + side; x += step) {
    const cv::Point a = view({x, view.min_y}), b = view({x, view.min_y + side});
    cv::line(image, a, b, kGrid, 1);
    cv::putText(image, AxisLabel(x), {a.x + 2, kSize - 4}, cv::FONT_HERSHEY_SIMPLEX, 0.35, kText,
                1);
  }
  for (double y = std::ceil(view.min_y / step) * step; y < view.min_y + side; y += step) {
    const cv::Point a = view({view.min_x, y}), b = view({view.min_x + side, y});
    cv::line(image, a, b, kGrid, 1);
    cv::putText(image, AxisLabel(y), {2, a.y - 2}, cv::FONT_HERSHEY_SIMPLEX, 0.35, kText, 1);
  }
  cv::putText(image, "x [m] (LIDAR frame)", {kSize - 170, kSize - 16}, cv::FONT_HERSHEY_SIMPLEX,
              0.4, kText, 1);
  cv::putText(image, "y [m]", {4, 14}, cv::FONT_HERSHEY_SIMPLEX, 0.4, kText, 1);
}

void DrawModel(cv::Mat& image, const View& view, const PalletModel& model, const Pose2d& pose,
               const std::vector<int>& matched, const cv::Scalar& colour) {
  const std::vector<BlockOutline> outline = ModelOutline(model, pose);
  for (size_t b = 0; b < outline.size(); ++b) {
    std::vector<cv::Point> corners;
    for (const Eigen::Vector2d& corner : outline[b]) corners.push_back(view(corner));
    const bool seen =
        std::find(matched.begin(), matched.end(), static_cast<int>(b)) != matched.end();
    cv::polylines(image, corners, true, colour, seen ? 2 : 1, cv::LINE_AA);
  }
  // The pallet frame: origin on the front face, x into the pallet.
  const cv::Point o = view(pose.Translation());
  cv::arrowedLine(image, o, view(pose.Transform({0.25, 0.0})), colour, 2, cv::LINE_AA, 0, 0.25);
}

// The 3-sigma position ellipse (99 % in each direction) is millimetres
// across, a pixel or two at the plot's scale: it is drawn in an inset of
// its own scale in the legend band (`inset`), with a scale bar, and a ring
// marks the pose it belongs to on the plot.
void DrawEllipseInset(cv::Mat& inset, cv::Mat& plot, const View& view, const Pose2d& pose,
                      const std::optional<Eigen::Matrix3d>& covariance) {
  cv::rectangle(inset, {0, 0}, {inset.cols - 1, inset.rows - 1}, kGrid, 1);
  cv::putText(inset, "3-sigma position", {6, 14}, cv::FONT_HERSHEY_SIMPLEX, 0.4, kText, 1,
              cv::LINE_AA);
  const CovarianceEllipse e =
      covariance ? PositionEllipse(covariance->topLeftCorner<2, 2>(), 3.0) : CovarianceEllipse{};
  if (!covariance || !(e.major > 0.0)) {
    cv::putText(inset, "none: not accepted", {6, 70}, cv::FONT_HERSHEY_SIMPLEX, 0.4, kText, 1,
                cv::LINE_AA);
    return;
  }
  cv::circle(plot, view(pose.Translation()), 7, kEllipse, 2, cv::LINE_AA);
  // The major semi-axis spans a third of the inset; the bar is the largest
  // round length that fits in as much.
  const double span = inset.cols / 3.0;
  const double scale = span / e.major;  // pixels per metre
  double bar = 0.0005;
  for (const double b : {0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5})
    if (b * scale <= span) bar = b;
  const cv::Point centre(inset.cols / 2, inset.rows / 2 + 4);
  cv::ellipse(inset, centre,
              cv::Size(std::max(1, static_cast<int>(e.major * scale)),
                       std::max(1, static_cast<int>(e.minor * scale))),
              -RadToDeg(e.angle), 0, 360, kEllipse, 2, cv::LINE_AA);
  cv::drawMarker(inset, centre, kText, cv::MARKER_CROSS, 8, 1);
  const int y = inset.rows - 10;
  cv::line(inset, {8, y}, {8 + static_cast<int>(bar * scale), y}, kText, 2);
  char label[64];
  std::snprintf(label, sizeof(label), "%g mm", bar * 1000.0);
  cv::putText(inset, label, {12 + static_cast<int>(bar * scale), y + 4}, cv::FONT_HERSHEY_SIMPLEX,
              0.38, kText, 1, cv::LINE_AA);
  std::snprintf(label, sizeof(label), "%.1f x %.1f mm", 1000.0 * e.major, 1000.0 * e.minor);
  cv::putText(inset, label, {6, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.38, kText, 1, cv::LINE_AA);
}

void Legend(cv::Mat& image, int line, const cv::Scalar& colour, const std::string& text) {
  const int y = kHeaderHeight + kSize + 18 + 18 * line;
  cv::rectangle(image, {10, y - 9}, {24, y + 2}, colour, cv::FILLED);
  cv::putText(image, text, {32, y}, cv::FONT_HERSHEY_SIMPLEX, 0.45, kText, 1, cv::LINE_AA);
}

// The pose drawn (the accepted pallet's, else the best rejected
// candidate's) with its deviation and matched blocks.
struct DrawnFit {
  std::optional<Pose2d> pose;
  ModelDeviation deviation;
  std::vector<int> matched_blocks;
  bool accepted = false;
};

DrawnFit FitToDraw(const LocalizeResult& result) {
  DrawnFit fit;
  fit.accepted = result.accepted && !result.pallets.empty();
  if (fit.accepted) {
    fit.pose = result.pallets.front().pose;
    fit.deviation = result.pallets.front().deviation;
    fit.matched_blocks = result.pallets.front().blocks_matched;
  } else if (result.best_rejected) {
    fit.pose = result.best_rejected->pose;
    fit.deviation = result.best_rejected->deviation;
    fit.matched_blocks = result.best_rejected->blocks_matched;
  }
  return fit;
}

// What the view must hold: the pallet and its surroundings, the prior's
// window, and the sensor when it is near; else the scan out to the
// detection range.
View ViewFor(const LocalizeRequest& request, const PalletModel& model, const PalletModel& drawn,
             const DrawnFit& fit, const std::vector<ScanPoint>& points,
             const LocalizerOptions& options) {
  std::vector<Eigen::Vector2d> must_show;
  const double reach = model.BoundingRadius() + 0.6;
  auto around = [&](const Eigen::Vector2d& c, double r) {
    for (const auto& d : {Eigen::Vector2d(r, r), Eigen::Vector2d(-r, -r)})
      must_show.push_back(c + d);
  };
  if (fit.pose) around(fit.pose->Transform({0.5 * drawn.max_x(), 0.0}), reach);
  if (request.prior) around(request.prior->Translation(), request.search.radius + 0.2);
  if (must_show.empty()) {
    for (const ScanPoint& p : points)
      if (p.range < options.max_detection_range) must_show.push_back(p.position);
  }
  must_show.push_back(Eigen::Vector2d::Zero());
  return FitView(must_show);
}

// The fit: the acceptance test's simulated points (matched or not), the
// model with its matched blocks, the covariance, and further pallets found
// (`model` as the request names it, drawn at each pallet's entry face).
void DrawFit(cv::Mat& plot, const View& view, const PalletModel& model, const PalletModel& drawn,
             const DrawnFit& fit, const AveragedScan& scan, const LocalizeResult& result,
             const LocalizerOptions& options) {
  const AcceptanceResult test = TestAcceptance(drawn, *fit.pose, scan, options.acceptance);
  for (size_t i = 0; i < test.simulated.size(); ++i) {
    const cv::Point q = view(test.simulated[i]);
    if (test.simulated_matched[i])
      cv::circle(plot, q, 3, kMatched, 1, cv::LINE_AA);
    else
      cv::drawMarker(plot, q, kUnmatched, cv::MARKER_TILTED_CROSS, 7, 1);
  }
  DrawModel(plot, view, drawn, *fit.pose, fit.matched_blocks, fit.accepted ? kAccepted : kRejected);
  for (size_t k = 1; fit.accepted && k < result.pallets.size(); ++k)
    DrawModel(plot, view, model.FaceView(result.pallets[k].entry_face), result.pallets[k].pose,
              result.pallets[k].blocks_matched, kAccepted);
}

// The title, the verdict (wrapped to the width) and the legend.
void DrawCaptions(cv::Mat& image, const std::string& title, const LocalizeResult& result,
                  bool accepted) {
  cv::putText(image, title, {12, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.5, kText, 1, cv::LINE_AA);
  char verdict[512];
  if (accepted) {
    const LocalizedPallet& best = result.pallets.front();
    std::snprintf(verdict, sizeof(verdict),
                  "ACCEPTED  x %.3f m  y %.3f m  theta %.2f deg  match %.2f  (%zu pallet(s))",
                  best.pose.x, best.pose.y, RadToDeg(best.pose.theta), best.match_ratio,
                  result.pallets.size());
  } else if (result.best_rejected) {
    std::snprintf(verdict, sizeof(verdict), "REJECTED  best candidate match %.2f: %s",
                  result.best_rejected->match_ratio, result.best_rejected->reason.c_str());
  } else {
    std::snprintf(verdict, sizeof(verdict), "REJECTED  %s", result.reason.c_str());
  }
  std::vector<std::string> lines = WrapText(verdict, 0.45, kSize - 24);
  if (lines.size() > static_cast<size_t>(kMaxVerdictLines)) {
    lines.resize(kMaxVerdictLines);
    lines.back() += " ...";
  }
  for (size_t i = 0; i < lines.size(); ++i)
    cv::putText(image, lines[i], {12, 42 + 17 * static_cast<int>(i)}, cv::FONT_HERSHEY_SIMPLEX,
                0.45, accepted ? kAccepted : kRejected, 1, cv::LINE_AA);
  Legend(image, 0, kPoints, "scan points (scans averaged)");
  Legend(image, 1, accepted ? kAccepted : kRejected,
         accepted ? "fitted model (thick: blocks matched), arrow: pallet x axis"
                  : "best rejected candidate (thick: blocks matched)");
  Legend(image, 2, kMatched, "ray-cast simulated points matched within the acceptance distance");
  Legend(image, 3, kUnmatched, "simulated points unmatched (x)");
  Legend(image, 4, kEllipse, "position covariance, 3 sigma: the inset at right, to its own scale");
  Legend(image, 5, kPrior, "prior and search window; triangle: the sensor");
}

Status WritePng(const std::string& png_path, const cv::Mat& image) {
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", image, png))
    return Status::Internal(png_path + ": PNG encoding failed");
  FILE* out = std::fopen(png_path.c_str(), "wb");
  if (out == nullptr) return Status::InvalidArgument(png_path + ": cannot be written");
  const bool written = std::fwrite(png.data(), 1, png.size(), out) == png.size();
  if (std::fclose(out) != 0 || !written) return Status::Internal(png_path + ": write failed");
  return Status::Ok();
}

}  // namespace

Status WriteLocalizePlot(const std::string& png_path, const std::string& title,
                         const LocalizeRequest& request, const PalletModel& pallet_model,
                         const LocalizeResult& result, const LocalizerOptions& options) {
  // Poses are entry poses of the face they name: the model is drawn in that face's frame.
  const EntryFace face = !result.pallets.empty() ? result.pallets.front().entry_face
                         : result.best_rejected  ? result.best_rejected->entry_face
                                                 : EntryFace::kShort;
  const PalletModel model = pallet_model.FaceView(face);
  StatusOr<AveragedScan> scan = AverageScans(request.scans, options.averaging);
  if (!scan.ok()) return scan.status();
  const std::vector<ScanPoint> points = ToPoints(*scan, options.range_sigma);
  const DrawnFit fit = FitToDraw(result);
  const PalletModel* drawn = &model;
  StatusOr<PalletModel> offset_model = model;
  if (fit.pose) {
    offset_model = WithDeviation(model, fit.deviation);
    if (offset_model.ok()) drawn = &*offset_model;
  }
  const View view = ViewFor(request, model, *drawn, fit, points, options);

  cv::Mat image(kHeaderHeight + kSize + kLegendHeight, kSize, CV_8UC3, kWhite);
  // The scene is drawn into the plot area only (OpenCV clips to it); the
  // header above and the legend below stay clear of far points.
  cv::Mat plot = image(cv::Rect(0, kHeaderHeight, kSize, kSize));
  DrawGrid(plot, view);
  cv::drawMarker(plot, view(Eigen::Vector2d::Zero()), kText, cv::MARKER_TRIANGLE_UP, 14, 2);
  if (request.prior) {
    const cv::Point c = view(request.prior->Translation());
    cv::circle(plot, c, static_cast<int>(request.search.radius * view.scale), kPrior, 1,
               cv::LINE_AA);
    const Pose2d& p = *request.prior;
    cv::arrowedLine(plot, c, view(p.Transform({0.3, 0.0})), kPrior, 1, cv::LINE_AA, 0, 0.3);
  }
  for (const ScanPoint& p : points) cv::circle(plot, view(p.position), 2, kPoints, cv::FILLED);
  if (fit.pose) DrawFit(plot, view, pallet_model, *drawn, fit, *scan, result, options);
  cv::Mat inset = image(
      cv::Rect(kSize - kInsetSize - 8, kHeaderHeight + kSize + 4, kInsetSize, kLegendHeight - 8));
  DrawEllipseInset(inset, plot, view, fit.pose.value_or(Pose2d{}),
                   fit.accepted ? std::optional<Eigen::Matrix3d>(result.pallets.front().covariance)
                                : std::nullopt);
  DrawCaptions(image, title, result, fit.accepted);
  return WritePng(png_path, image);
}

}  // namespace palletdock::palletctl
