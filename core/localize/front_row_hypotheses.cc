#include "core/localize/front_row_hypotheses.h"

#include <algorithm>
#include <cmath>

#include "core/model/model_deviation.h"

namespace palletdock {
namespace {

// A cluster ends where the next return is farther than this many beam
// spacings (at its range) or this absolute distance away: the adaptive
// breakpoint rule, so that a face seen at a grazing angle stays one cluster.
constexpr double kBreakBeamSpacings = 6.0;
constexpr double kBreakMinimum = 0.04;

struct Cluster {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // of its points
  Eigen::Vector2d nearest = Eigen::Vector2d::Zero(); // point nearest the sensor
  double extent = 0.0;                               // first to last point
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
  for (const ScanPoint& p : points) {
    const Eigen::Vector2d q = pose.InverseTransform(p.position);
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
    } else if (q.x() > -tolerance && q.x() < 0.1 && q.y() > model.min_y() && q.y() < model.max_y()) {
      score -= 2;  // solid in a fork opening
    } else if (q.x() < -tolerance) {
      score -= 2;  // in front of the face, within its width
    }
  }
  return score;
}

}  // namespace

std::vector<Pose2d> FrontRowHypotheses(const PalletModel& model,
                                       const std::vector<ScanPoint>& points,
                                       double angle_increment, double tolerance,
                                       int max_hypotheses) {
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

  std::vector<Scored> scored;
  for (size_t i = 0; i < clusters.size(); ++i) {
    for (size_t j = 0; j < clusters.size(); ++j) {
      if (i == j) continue;
      const Eigen::Vector2d d = clusters[j].centre - clusters[i].centre;
      const double distance = d.norm();
      if (distance > widest || distance < 1e-3) continue;
      const Eigen::Vector2d along = d / distance;  // the pallet's +y across its face
      // +x into the pallet, away from the sensor: y turned clockwise.
      const Eigen::Vector2d into(along.y(), -along.x());
      if (into.dot(clusters[i].centre) <= 0.0) continue;  // the face would look away
      for (size_t a = 0; a < ys.size(); ++a) {
        for (size_t b = a + 1; b < ys.size(); ++b) {
          if (std::abs((ys[b] - ys[a]) - distance) > tolerance) continue;
          // Cluster i is block a; the face line runs through the nearest
          // points, the clusters' centres lie a little behind it.
          const double front_offset =
              std::min((clusters[i].nearest - clusters[i].centre).dot(into),
                       (clusters[j].nearest - clusters[j].centre).dot(into));
          const Eigen::Vector2d origin =
              clusters[i].centre - ys[a] * along + front_offset * into;
          const Pose2d pose{origin.x(), origin.y(), std::atan2(into.y(), into.x())};
          scored.push_back({pose, FrontFaceScore(model, rows.front(), pose, points, tolerance)});
        }
      }
    }
  }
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
