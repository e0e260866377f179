#include "core/localize/front_row_hypotheses.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "core/model/model_deviation.h"

namespace palletdock {
namespace {

// A cluster ends where the next return is farther than this many beam
// spacings (at its range) or this absolute distance away: the adaptive
// breakpoint rule, so that a face seen at a grazing angle stays one cluster.
constexpr double kBreakBeamSpacings = 6.0;
constexpr double kBreakMinimum = 0.04;
// Work bounds for a cluttered scan: pairs proposed, and proposals scored
// against the points (each scoring visits every point).
constexpr size_t kMaxProposals = 4000;
constexpr size_t kMaxScored = 400;

struct Cluster {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();   // of its points
  Eigen::Vector2d nearest = Eigen::Vector2d::Zero();  // point nearest the sensor
  double extent = 0.0;                                // first to last point
};

std::vector<Cluster> Clusters(const std::vector<ScanPoint>& points, double angle_increment,
                              double max_extent) {
  std::vector<Cluster> clusters;
  size_t begin = 0;
  for (size_t i = 1; i <= points.size(); ++i) {
    const bool ends =
        i == points.size() || points[i].beam - points[i - 1].beam > 2 ||
        (points[i].position - points[i - 1].position).norm() >
            std::max(kBreakMinimum, kBreakBeamSpacings * points[i - 1].range * angle_increment);
    if (!ends) continue;
    Cluster c;
    c.extent = (points[i - 1].position - points[begin].position).norm();
    if (c.extent <= max_extent) {
      double nearest = 1e300;
      for (size_t k = begin; k < i; ++k) {
        c.centre += points[k].position;
        if (points[k].range < nearest) {
          nearest = points[k].range;
          c.nearest = points[k].position;
        }
      }
      c.centre /= static_cast<double>(i - begin);
      clusters.push_back(c);
    }
    begin = i;
  }
  return clusters;
}

struct Scored {
  Pose2d pose;
  int support = 0;
};

// How well a front face at `pose` explains the points about it: points on
// the front row's faces count for it, points where its fork openings are
// (between the blocks, from the face line into the pallet) or in front of
// it within its width count twice against it. A wall or a rack beam broken
// into block-sized pieces has points across the openings; a pallet has none.
int FrontFaceScore(const PalletModel& model, const BlockRow& front, const Pose2d& pose,
                   const std::vector<ScanPoint>& points, double tolerance) {
  int score = 0;
  const double face_depth = 0.5 * tolerance;
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  // Only points within the face's half-diagonal can count (a cheap test
  // before the rotation: this runs for every proposal on every point).
  const double reach = std::hypot(0.2, std::max(-model.min_y(), model.max_y()) + tolerance);
  for (const ScanPoint& p : points) {
    const double dx = p.position.x() - pose.x, dy = p.position.y() - pose.y;
    if (dx * dx + dy * dy > reach * reach) continue;
    const Eigen::Vector2d q(c * dx + s * dy, -s * dx + c * dy);
    if (q.x() < -0.2 || q.x() > 0.2 || q.y() < model.min_y() - tolerance ||
        q.y() > model.max_y() + tolerance)
      continue;
    bool on_block = false;
    for (const int b : front.blocks) {
      const PalletBlock& k = model.blocks()[b];
      if (std::abs(q.y() - k.y) < 0.5 * k.width + face_depth) on_block = true;
    }
    if (on_block) {
      if (std::abs(q.x()) < tolerance) ++score;
    } else if (q.x() > -tolerance && q.x() < 0.1 && q.y() > model.min_y() &&
               q.y() < model.max_y()) {
      score -= 2;  // solid in a fork opening
    } else if (q.x() < -tolerance) {
      score -= 2;  // in front of the face, within its width
    }
  }
  return score;
}

}  // namespace

std::vector<Pose2d> FrontRowHypotheses(const PalletModel& model,
                                       const std::vector<ScanPoint>& points, double angle_increment,
                                       double tolerance, int max_hypotheses) {
  const std::vector<BlockRow> rows = BlockRows(model);
  if (rows.empty() || rows.front().blocks.size() < 2 || max_hypotheses < 1) return {};
  std::vector<double> ys;  // the front row's block centres across the face
  double max_block = 0.0;
  for (const int b : rows.front().blocks) {
    ys.push_back(model.blocks()[b].y);
    max_block = std::max(max_block, model.blocks()[b].width + model.blocks()[b].depth);
  }
  std::sort(ys.begin(), ys.end());
  // A block seen at an angle shows its front and one side face.
  const std::vector<Cluster> clusters =
      Clusters(points, angle_increment, max_block + 2.0 * tolerance);
  const double widest = ys.back() - ys.front() + tolerance;

  // Clusters by grid cell of the widest pair's size, so that each cluster
  // is paired only with its neighbours: a cluttered scan has thousands.
  const double cell = std::max(widest, 0.05);
  auto key = [&](const Eigen::Vector2d& p) {
    return std::make_pair(static_cast<long>(std::floor(p.x() / cell)),
                          static_cast<long>(std::floor(p.y() / cell)));
  };
  std::map<std::pair<long, long>, std::vector<int>> grid;
  for (size_t i = 0; i < clusters.size(); ++i)
    grid[key(clusters[i].centre)].push_back(static_cast<int>(i));
  auto clusters_near = [&](const Eigen::Vector2d& p, double radius, auto&& visit) {
    const auto [cx, cy] = key(p);
    const long reach = static_cast<long>(std::ceil(radius / cell));
    for (long gx = cx - reach; gx <= cx + reach; ++gx) {
      for (long gy = cy - reach; gy <= cy + reach; ++gy) {
        const auto it = grid.find({gx, gy});
        if (it == grid.end()) continue;
        for (const int j : it->second) visit(j);
      }
    }
  };

  // Proposals with their support: the front-row blocks that have a cluster
  // where the pose puts them (cheap); the best are then scored on the points.
  std::vector<Scored> scored;
  for (size_t i = 0; i < clusters.size() && scored.size() < kMaxProposals; ++i) {
    clusters_near(clusters[i].centre, widest, [&](int j) {
      if (static_cast<int>(i) == j || scored.size() >= kMaxProposals) return;
      const Eigen::Vector2d d = clusters[j].centre - clusters[i].centre;
      const double distance = d.norm();
      if (distance > widest || distance < 1e-3) return;
      const Eigen::Vector2d along = d / distance;  // the pallet's +y across its face
      // +x into the pallet, away from the sensor: y turned clockwise.
      const Eigen::Vector2d into(along.y(), -along.x());
      if (into.dot(clusters[i].centre) <= 0.0) return;  // the face would look away
      for (size_t a = 0; a < ys.size(); ++a) {
        for (size_t b = a + 1; b < ys.size(); ++b) {
          if (std::abs((ys[b] - ys[a]) - distance) > tolerance) continue;
          // Cluster i is block a; the face line runs through the nearest
          // points, the clusters' centres lie a little behind it.
          const double front_offset =
              std::min((clusters[i].nearest - clusters[i].centre).dot(into),
                       (clusters[j].nearest - clusters[j].centre).dot(into));
          const Eigen::Vector2d origin = clusters[i].centre - ys[a] * along + front_offset * into;
          const Pose2d pose{origin.x(), origin.y(), std::atan2(into.y(), into.x())};
          int support = 0;
          for (const double y : ys) {
            const Eigen::Vector2d expected = origin + y * along;
            bool found = false;
            clusters_near(expected, tolerance + 0.5 * max_block, [&](int k) {
              found = found ||
                      (clusters[k].nearest - expected).norm() < 2.0 * tolerance + 0.5 * max_block;
            });
            support += found;
          }
          scored.push_back({pose, support});
        }
      }
    });
  }
  std::stable_sort(scored.begin(), scored.end(),
                   [](const Scored& a, const Scored& b) { return a.support > b.support; });
  if (scored.size() > kMaxScored) scored.resize(kMaxScored);
  for (Scored& s : scored)
    s.support = FrontFaceScore(model, rows.front(), s.pose, points, tolerance);
  std::stable_sort(scored.begin(), scored.end(),
                   [](const Scored& a, const Scored& b) { return a.support > b.support; });
  std::vector<Pose2d> out;
  for (const Scored& s : scored) {
    if (static_cast<int>(out.size()) >= max_hypotheses) break;
    const bool seen = std::any_of(out.begin(), out.end(), [&](const Pose2d& o) {
      return std::hypot(o.x - s.pose.x, o.y - s.pose.y) < 0.05 &&
             std::abs(std::remainder(o.theta - s.pose.theta, 2.0 * M_PI)) < 0.05;
    });
    if (!seen) out.push_back(s.pose);
  }
  return out;
}

}  // namespace palletdock
