#include "client/palletctl/docking_plot.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace palletdock::palletctl {
namespace {

constexpr int kWidth = 1000, kMapHeight = 640, kErrorHeight = 300;
// The map's plotting area inside its panel: room for tick labels left and
// below, and for the legend above.
constexpr int kLeft = 70, kRight = 20, kTop = 110, kBottom = 50;
const cv::Scalar kInk(30, 30, 30), kGrid(232, 232, 232), kPlanned(200, 90, 20),
    kDriven(30, 30, 220), kEstimated(0, 170, 230), kPallet(60, 110, 170), kGoal(0, 140, 0);
constexpr auto kFont = cv::FONT_HERSHEY_SIMPLEX;

void Text(cv::Mat& image, const std::string& text, cv::Point at, double size = 0.45) {
  cv::putText(image, text, at, kFont, size, kInk, 1, cv::LINE_AA);
}

std::string Format(const char* format, double v) {
  if (std::abs(v) < 1e-9) v = 0.0;  // no "-0.0" tick
  char text[64];
  std::snprintf(text, sizeof(text), format, v);
  return text;
}

// Metres of the map to pixels: equal scale on both axes, y up.
struct MapView {
  double lo_x, lo_y, scale;
  int height;
  cv::Point operator()(const Eigen::Vector2d& p) const {
    return {static_cast<int>(std::lround(kLeft + (p.x() - lo_x) * scale)),
            static_cast<int>(std::lround(height - kBottom - (p.y() - lo_y) * scale))};
  }
};

MapView FitMap(const DockingPlot& plot) {
  double lo_x = HUGE_VAL, hi_x = -HUGE_VAL, lo_y = HUGE_VAL, hi_y = -HUGE_VAL;
  auto grow = [&](const Eigen::Vector2d& p) {
    lo_x = std::min(lo_x, p.x()), hi_x = std::max(hi_x, p.x());
    lo_y = std::min(lo_y, p.y()), hi_y = std::max(hi_y, p.y());
  };
  for (const auto* line : {&plot.planned, &plot.driven, &plot.estimated})
    for (const Eigen::Vector2d& p : *line) grow(p);
  for (const BlockOutline& b : plot.pallet)
    for (const Eigen::Vector2d& c : b) grow(c);
  if (plot.start) grow(*plot.start);
  if (!std::isfinite(lo_x)) lo_x = lo_y = 0.0, hi_x = hi_y = 1.0;
  const double w = kWidth - kLeft - kRight, h = kMapHeight - kTop - kBottom;
  const double scale =
      std::min(w / std::max(hi_x - lo_x + 0.4, 0.5), h / std::max(hi_y - lo_y + 0.4, 0.5));
  // Centred in the plotting area.
  const double cx = 0.5 * (lo_x + hi_x), cy = 0.5 * (lo_y + hi_y);
  return {cx - 0.5 * w / scale, cy - 0.5 * h / scale, scale, kMapHeight};
}

void DrawMapAxes(cv::Mat& map, const MapView& view, const std::string& frame) {
  const double w = (kWidth - kLeft - kRight) / view.scale;
  const double h = (kMapHeight - kTop - kBottom) / view.scale;
  const double step = std::max(w, h) > 8.0 ? 1.0 : 0.5;
  for (double x = std::ceil(view.lo_x / step) * step; x <= view.lo_x + w; x += step) {
    const cv::Point a = view({x, view.lo_y}), b = view({x, view.lo_y + h});
    cv::line(map, a, b, kGrid);
    Text(map, Format("%.1f", x), {a.x - 12, a.y + 18}, 0.4);
  }
  for (double y = std::ceil(view.lo_y / step) * step; y <= view.lo_y + h; y += step) {
    const cv::Point a = view({view.lo_x, y}), b = view({view.lo_x + w, y});
    cv::line(map, a, b, kGrid);
    Text(map, Format("%.1f", y), {kLeft - 42, a.y + 5}, 0.4);
  }
  cv::rectangle(map, view({view.lo_x, view.lo_y}), view({view.lo_x + w, view.lo_y + h}),
                cv::Scalar(190, 190, 190));
  Text(map, "x [m] (" + frame + ")", {kWidth / 2 - 120, kMapHeight - 12});
  Text(map, "y [m]", {8, kTop - 8});
}

void Polyline(cv::Mat& image, const MapView& view, const std::vector<Eigen::Vector2d>& line,
              const cv::Scalar& colour, int width) {
  std::vector<cv::Point> pixels;
  for (const Eigen::Vector2d& p : line) pixels.push_back(view(p));
  if (pixels.size() > 1) cv::polylines(image, pixels, false, colour, width, cv::LINE_AA);
}

void GoalArrow(cv::Mat& image, cv::Point from, cv::Point to) {
  cv::arrowedLine(image, from, to, kGoal, 2, cv::LINE_AA, 0, 0.3);
}

// Every mark of the map, with its sample drawn as it is on the map.
void DrawLegend(cv::Mat& map, const DockingPlot& plot) {
  int x = 15, y = 52;
  auto entry = [&](const std::string& text, auto&& sample) {
    sample(cv::Point(x, y - 4));
    Text(map, text, {x + 38, y});
    x += 48 + static_cast<int>(text.size()) * 8;
    if (x > kWidth - 250) x = 15, y += 24;
  };
  entry("planned path", [&](cv::Point p) { cv::line(map, p, p + cv::Point(30, 0), kPlanned, 3); });
  entry("driven (true)", [&](cv::Point p) { cv::line(map, p, p + cv::Point(30, 0), kDriven, 1); });
  if (!plot.estimated.empty())
    entry("estimate (server's)",
          [&](cv::Point p) { cv::line(map, p, p + cv::Point(30, 0), kEstimated, 1); });
  if (!plot.pallet.empty())
    entry("pallet blocks (true)", [&](cv::Point p) {
      cv::rectangle(map, p + cv::Point(8, -6), p + cv::Point(22, 6), kPallet, cv::FILLED);
    });
  if (plot.start)
    entry("start", [&](cv::Point p) { cv::circle(map, p + cv::Point(15, 0), 5, kInk, 2); });
  if (plot.goal)
    entry("docking goal, arrow: its heading",
          [&](cv::Point p) { GoalArrow(map, p, p + cv::Point(30, 0)); });
}

void DrawMap(cv::Mat& map, const DockingPlot& plot) {
  const MapView view = FitMap(plot);
  DrawMapAxes(map, view, plot.frame);
  for (const BlockOutline& block : plot.pallet) {
    std::vector<cv::Point> poly;
    for (const Eigen::Vector2d& c : block) poly.push_back(view(c));
    cv::fillConvexPoly(map, poly, kPallet, cv::LINE_AA);
  }
  Polyline(map, view, plot.planned, kPlanned, 3);
  Polyline(map, view, plot.estimated, kEstimated, 1);
  Polyline(map, view, plot.driven, kDriven, 1);
  if (plot.start) cv::circle(map, view(*plot.start), 5, kInk, 2, cv::LINE_AA);
  if (plot.goal) {
    const Pose2d& g = *plot.goal;
    GoalArrow(map, view(g.Translation()), view(g.Transform({0.3, 0.0})));
  }
  Text(map, plot.title, {15, 25}, 0.55);
  DrawLegend(map, plot);
}

void DrawFollowingError(cv::Mat& image, int top_of_panel, const DockingPlot& plot) {
  const int top = top_of_panel + 30, bottom = top_of_panel + kErrorHeight - 55;
  const int left = kLeft + 20, right = kWidth - 30;
  double max_mm = 1.0;
  for (const Eigen::Vector2d& e : plot.following_error)
    max_mm = std::max(max_mm, 1000.0 * std::abs(e.y()));
  max_mm = std::ceil(max_mm);
  const double length = std::max(plot.path_length, 0.1);
  auto pixel = [&](double s, double mm) {
    return cv::Point(static_cast<int>(left + (right - left) * std::clamp(s / length, 0.0, 1.05)),
                     static_cast<int>((top + bottom) / 2 - (bottom - top) / 2 * mm / max_mm));
  };
  cv::line(image, {0, top_of_panel}, {kWidth, top_of_panel}, kInk, 1);
  cv::rectangle(image, {left, top}, {right, bottom}, cv::Scalar(200, 200, 200));
  cv::line(image, pixel(0, 0), pixel(length, 0), cv::Scalar(160, 160, 160));
  for (size_t i = 1; i < plot.following_error.size(); ++i) {
    const Eigen::Vector2d& a = plot.following_error[i - 1];
    const Eigen::Vector2d& b = plot.following_error[i];
    cv::line(image, pixel(a.x(), 1000.0 * a.y()), pixel(b.x(), 1000.0 * b.y()), kDriven, 1,
             cv::LINE_AA);
  }
  for (const double mm : {max_mm, 0.0, -max_mm})
    Text(image, Format("%+.0f", mm), {left - 42, pixel(0, mm).y + 5}, 0.4);
  const double step = length > 4.0 ? 1.0 : length > 1.5 ? 0.5 : 0.25;
  for (double s = 0.0; s <= length + 1e-9; s += step)
    Text(image, Format("%.2f", s), {pixel(s, 0).x - 14, bottom + 18}, 0.4);
  Text(image, "path length s [m]", {(left + right) / 2 - 70, bottom + 40});
  Text(image, plot.following_error_label + " [mm]", {left, top - 10});
}

}  // namespace

bool HasPngSuffix(const std::string& path) {
  if (path.size() < 5) return false;  // a name before the suffix
  std::string suffix = path.substr(path.size() - 4);
  for (char& c : suffix) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return suffix == ".png";
}

Status WriteDockingPlot(const std::string& png_path, const DockingPlot& plot) {
  cv::Mat image(kMapHeight + kErrorHeight, kWidth, CV_8UC3, cv::Scalar(255, 255, 255));
  // Drawing into the map's own view keeps its lines out of the error panel.
  cv::Mat map = image(cv::Rect(0, 0, kWidth, kMapHeight));
  DrawMap(map, plot);
  DrawFollowingError(image, kMapHeight, plot);
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", image, png))
    return Status::Internal(png_path + ": PNG encoding failed");
  FILE* out = std::fopen(png_path.c_str(), "wb");
  if (out == nullptr) return Status::InvalidArgument(png_path + ": cannot be written");
  const bool written = std::fwrite(png.data(), 1, png.size(), out) == png.size();
  if (std::fclose(out) != 0 || !written) return Status::Internal(png_path + ": write failed");
  return Status::Ok();
}

}  // namespace palletdock::palletctl
