#include "core/localize/deviation_estimator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "core/model/model_deviation.h"

namespace palletdock {
namespace {

// std::hypot guards against overflow at a cost this innermost loop cannot
// afford (it was an eighth of a real detection's time); distances here are
// metres.
inline double Norm(double a, double b) { return std::sqrt(a * a + b * b); }

// Distance from q to the faces of `b` shifted by `dx` that a sensor at `s`
// (both in the pallet frame) can see; `front_residual` is set to the signed
// x-distance to the front face when that face is the nearest one.
double VisibleBlockDistance(const PalletBlock& b, double dx, const Eigen::Vector2d& q,
                            const Eigen::Vector2d& s, double* front_residual) {
  const double x0 = b.x + dx - 0.5 * b.depth, x1 = b.x + dx + 0.5 * b.depth;
  const double y0 = b.y - 0.5 * b.width, y1 = b.y + 0.5 * b.width;
  double best = std::numeric_limits<double>::infinity();
  *front_residual = std::numeric_limits<double>::quiet_NaN();
  auto along_y = [&](double face_x) {  // face x = face_x, spanning y0..y1
    const double cy = std::clamp(q.y(), y0, y1);
    return Norm(q.x() - face_x, q.y() - cy);
  };
  auto along_x = [&](double face_y) {
    const double cx = std::clamp(q.x(), x0, x1);
    return Norm(q.x() - cx, q.y() - face_y);
  };
  if (s.x() < x0) {
    best = along_y(x0);
    if (q.y() >= y0 && q.y() <= y1) *front_residual = q.x() - x0;
  }
  if (s.x() > x1) best = std::min(best, along_y(x1));
  double side = std::numeric_limits<double>::infinity();
  if (s.y() < y0) side = along_x(y0);
  if (s.y() > y1) side = std::min(side, along_x(y1));
  if (side < best) {
    best = side;
    *front_residual = std::numeric_limits<double>::quiet_NaN();
  }
  return best;
}

// How well the visible faces of `blocks` of `model`, shifted by `dx` and
// scaled across by `scale`, explain `near`: the points within
// `match_distance` of them, and their truncated squared distances summed (a
// robust cost whose minimum is far sharper than the count's plateau). With
// `front_residuals`, the signed x-residuals of the points on a front face.
struct Fit {
  int count = 0;
  double cost = 0.0;
};

Fit FitOf(const PalletModel& model, const std::vector<int>& blocks, double dx, double scale,
          const std::vector<Eigen::Vector2d>& near, const Eigen::Vector2d& sensor,
          double match_distance, std::vector<double>* front_residuals = nullptr) {
  Fit fit;
  // The blocks as this fit places them, once for all the points.
  std::vector<PalletBlock> placed;
  placed.reserve(blocks.size());
  for (const int b : blocks) {
    placed.push_back(model.blocks()[b]);
    placed.back().y *= 1.0 + scale;
  }
  for (const Eigen::Vector2d& q : near) {
    double best = match_distance;
    double best_front = std::numeric_limits<double>::quiet_NaN();
    for (const PalletBlock& block : placed) {
      double front;
      const double d = VisibleBlockDistance(block, dx, q, sensor, &front);
      if (d < best) {
        best = d;
        best_front = front;
      }
    }
    fit.cost += best * best;
    if (best < match_distance) {
      ++fit.count;
      if (front_residuals && std::isfinite(best_front)) front_residuals->push_back(best_front);
    }
  }
  return fit;
}

// The points of `near` a fit of `blocks` shifted along x by up to `shift`
// can reach within `match_distance`; `left_out` counts the others. Each of
// those lies at least the match distance from every face of the row at
// every shift and adds match_distance^2 to every cost on the grid, so a
// fit over the band plus that constant (FitOfBand) is the fit over all of
// `near`: the width and row searches ask each point a few dozen times, and
// most of the footprint's points belong to other rows.
struct Band {
  std::vector<Eigen::Vector2d> points;
  int left_out = 0;
};

Band RowBand(const PalletModel& model, const std::vector<int>& blocks, double shift,
             const std::vector<Eigen::Vector2d>& near, double match_distance) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const int b : blocks) {
    const PalletBlock& block = model.blocks()[b];
    lo = std::min(lo, block.x - 0.5 * block.depth);
    hi = std::max(hi, block.x + 0.5 * block.depth);
  }
  lo -= shift + match_distance;
  hi += shift + match_distance;
  Band band;
  for (const Eigen::Vector2d& q : near) {
    if (q.x() > lo && q.x() < hi)
      band.points.push_back(q);
    else
      ++band.left_out;
  }
  return band;
}

Fit FitOfBand(const PalletModel& model, const std::vector<int>& blocks, double dx, double scale,
              const Band& band, const Eigen::Vector2d& sensor, double match_distance,
              std::vector<double>* front_residuals = nullptr) {
  Fit fit = FitOf(model, blocks, dx, scale, band.points, sensor, match_distance, front_residuals);
  fit.cost += band.left_out * match_distance * match_distance;
  return fit;
}

// The grid value in -bound..bound of least cost; nullopt when fewer than
// min_points points are near there.
template <typename FitAt>
std::optional<double> BestOnGrid(double bound, double step, int min_points, const FitAt& fit_at) {
  const int steps = static_cast<int>(std::floor(bound / step + 1e-9));
  std::optional<double> best;
  Fit best_fit;
  for (int k = -steps; k <= steps; ++k) {
    const Fit f = fit_at(k * step);
    // Ties go to the value nearer the drawing (the grid runs outwards from
    // -bound, so compare magnitudes).
    if (!best || f.cost < best_fit.cost - 1e-12 ||
        (std::abs(f.cost - best_fit.cost) <= 1e-12 && std::abs(k * step) < std::abs(*best))) {
      best = k * step;
      best_fit = f;
    }
  }
  if (!best || best_fit.count < min_points) return std::nullopt;
  return best;
}

double Median(std::vector<double> values) {
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

// Each block behind the front row, after its row's offset, moved within
// options.max_block_offset along x and y to where its own points put it
// (least truncated squared distance on a grid). The front row stays where
// the model has it: the pose is defined by it.
void EstimateBlockOffsets(const PalletModel& model, const std::vector<BlockRow>& rows,
                          const std::vector<Eigen::Vector2d>& near, const Eigen::Vector2d& sensor,
                          double match_distance, const DeviationOptions& options,
                          ModelDeviation* deviation) {
  const size_t n = model.blocks().size();
  deviation->block_dx.assign(n, 0.0);
  deviation->block_dy.assign(n, 0.0);
  const double bound = options.max_block_offset;
  const int steps = static_cast<int>(std::floor(bound / options.step + 1e-9));
  bool any = false;
  for (size_t r = 1; r < rows.size(); ++r) {
    for (const int b : rows[r].blocks) {
      PalletBlock block = model.blocks()[b];
      block.x += deviation->row_offsets[r];
      block.y *= 1.0 + deviation->width_scale;
      const double reach = bound + match_distance;
      std::vector<Eigen::Vector2d> mine;
      for (const Eigen::Vector2d& q : near) {
        if (std::abs(q.x() - block.x) < 0.5 * block.depth + reach &&
            std::abs(q.y() - block.y) < 0.5 * block.width + reach)
          mine.push_back(q);
      }
      if (static_cast<int>(mine.size()) < options.min_points) continue;
      double best_cost = std::numeric_limits<double>::infinity();
      int best_count = 0;
      double best_dx = 0.0, best_dy = 0.0;
      for (int i = -steps; i <= steps; ++i) {
        for (int j = -steps; j <= steps; ++j) {
          PalletBlock moved = block;
          moved.y += j * options.step;
          double cost = 0.0;
          int count = 0;
          for (const Eigen::Vector2d& q : mine) {
            double front;
            const double d = std::min(
                match_distance, VisibleBlockDistance(moved, i * options.step, q, sensor, &front));
            cost += d * d;
            count += d < match_distance;
          }
          const double magnitude = std::hypot(i, j);
          if (cost < best_cost - 1e-12 ||
              (std::abs(cost - best_cost) <= 1e-12 &&
               magnitude < std::hypot(best_dx, best_dy) / options.step)) {
            best_cost = cost;
            best_count = count;
            best_dx = i * options.step;
            best_dy = j * options.step;
          }
        }
      }
      if (best_count < options.min_points) continue;
      deviation->block_dx[b] = best_dx;
      deviation->block_dy[b] = best_dy;
      any = any || best_dx != 0.0 || best_dy != 0.0;
    }
  }
  if (!any) {
    deviation->block_dx.clear();
    deviation->block_dy.clear();
  }
}

// A row seen by too few points to place it (far off, a beam or two through
// the fork openings) stands as the deepest placed row says: a real pallet's
// rows are deeper than drawn by a share of their depth, its spacing, and the
// share carries over. Left at the drawing, the rear row of a pallet whose
// middle row stands 4 cm deep was looked for 8 cm before the returns that
// reached it, and the test called the row missing (simulated worn pallets
// from 3-4 m with the field scanner). Only a row placed deeper than drawn
// and within its bound says so: one at its bound is a fit that ran out of
// room (a half EUR pallet's side taken for its front), one nearer than
// drawn is no spacing of a real pallet.
template <typename Bound>
void ExtendSpacingToUnplacedRows(const std::vector<BlockRow>& rows, const std::vector<bool>& placed,
                                 const Bound& row_bound, ModelDeviation* deviation) {
  int deepest = -1;
  for (size_t r = 1; r < rows.size(); ++r)
    if (placed[r]) deepest = static_cast<int>(r);
  if (deepest < 0) return;
  const double offset = deviation->row_offsets[deepest];
  if (offset <= 0.0 || offset >= row_bound(deepest) - 1e-9) return;
  const double share = offset / (rows[deepest].x - rows.front().x);
  for (size_t r = 1; r < rows.size(); ++r) {
    if (placed[r]) continue;
    deviation->row_offsets[r] =
        std::clamp(share * (rows[r].x - rows.front().x), -row_bound(r), row_bound(r));
  }
}

}  // namespace

ModelDeviation EstimateDeviation(const PalletModel& model, const Pose2d& pose,
                                 const std::vector<ScanPoint>& points, double match_distance,
                                 const DeviationOptions& options) {
  const std::vector<BlockRow> rows = BlockRows(model);
  ModelDeviation deviation;
  deviation.row_offsets.assign(rows.size(), 0.0);
  if (!options.enabled || rows.empty()) return deviation;
  const PoseTransform transform(pose);
  const Eigen::Vector2d sensor = transform.InverseTransform(Eigen::Vector2d::Zero());
  const double reach_x = match_distance + options.min_row_bound +
                         options.max_row_fraction * (rows.back().x - rows.front().x);
  const double reach_y =
      match_distance +
      options.max_width_scale * std::max(std::abs(model.min_y()), std::abs(model.max_y()));
  std::vector<Eigen::Vector2d> near;  // pallet frame, within reach of the footprint
  for (const ScanPoint& p : points) {
    const Eigen::Vector2d q = transform.InverseTransform(p.position);
    if (q.x() > model.min_x() - reach_x && q.x() < model.max_x() + reach_x &&
        q.y() > model.min_y() - reach_y && q.y() < model.max_y() + reach_y)
      near.push_back(q);
  }

  if (rows.front().blocks.size() >= 2 && options.max_width_scale > 0.0) {
    const Band band = RowBand(model, rows.front().blocks, 0.0, near, match_distance);
    const std::optional<double> scale =
        BestOnGrid(options.max_width_scale, options.step, options.min_points, [&](double s) {
          return FitOfBand(model, rows.front().blocks, 0.0, s, band, sensor, match_distance);
        });
    if (scale) deviation.width_scale = *scale;
  }
  auto row_bound = [&](size_t r) {
    return std::max(options.min_row_bound, options.max_row_fraction * (rows[r].x - rows.front().x));
  };
  std::vector<bool> placed(rows.size(), false);
  for (size_t r = 1; r < rows.size(); ++r) {
    const double bound = row_bound(r);
    const Band band = RowBand(model, rows[r].blocks, bound, near, match_distance);
    const std::optional<double> dx =
        BestOnGrid(bound, options.step, options.min_points, [&](double d) {
          return FitOfBand(model, rows[r].blocks, d, deviation.width_scale, band, sensor,
                           match_distance);
        });
    if (!dx) continue;
    placed[r] = true;
    // Below the grid's step: the median residual on the row's front faces
    // puts the row where its faces are.
    std::vector<double> residuals;
    FitOfBand(model, rows[r].blocks, *dx, deviation.width_scale, band, sensor, match_distance,
              &residuals);
    const double refined = residuals.empty() ? *dx : *dx + Median(residuals);
    deviation.row_offsets[r] = std::clamp(refined, -bound, bound);
  }
  ExtendSpacingToUnplacedRows(rows, placed, row_bound, &deviation);
  if (options.max_block_offset > 0.0)
    EstimateBlockOffsets(model, rows, near, sensor, match_distance, options, &deviation);
  // Deviations the sensor cannot resolve from noise are taken as none: on a
  // pallet true to its drawing they would only add noise to the pose.
  // Rows are resolved to about half the match distance; the spacing across
  // the face, seen on both outer blocks' sides, to a sixth of it.
  const double half_width = std::max(std::abs(model.min_y()), std::abs(model.max_y()));
  if (std::abs(deviation.width_scale) * half_width < match_distance / 6.0)
    deviation.width_scale = 0.0;
  for (double& offset : deviation.row_offsets)
    if (std::abs(offset) < 0.5 * match_distance) offset = 0.0;
  return deviation;
}

}  // namespace palletdock
