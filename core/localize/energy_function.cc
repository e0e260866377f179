#include "core/localize/energy_function.h"

#include <array>
#include <cmath>

namespace palletdock {
namespace {

// Beyond this many sigmas a point's term is below 1e-4 of a perfect match:
// it is skipped.
constexpr double kCutoffSigmas = 9.2;
constexpr int kTableSize = 2048;

// exp(-t) on [0, kCutoffSigmas], linearly interpolated: relative error below
// 3e-6, several times cheaper than std::exp in the innermost loop.
struct ExpTable {
  ExpTable() {
    for (int i = 0; i <= kTableSize; ++i) values[i] = std::exp(-kCutoffSigmas * i / kTableSize);
  }
  double operator()(double t) const {
    const double u = t * (kTableSize / kCutoffSigmas);
    const int i = static_cast<int>(u);
    return values[i] + (u - i) * (values[i + 1] - values[i]);
  }
  std::array<double, kTableSize + 2> values{};
};

const ExpTable& Table() {
  static const ExpTable table;
  return table;
}

}  // namespace

EnergyFunction::EnergyFunction(const ModelDistanceField& field,
                               const std::vector<Eigen::Vector2d>& points, double sigma, double k)
    : field_(field), points_(points), sigma_(sigma), k_(k) {}

EnergyFunction EnergyFunction::Near(const Pose2d& start, double travel,
                                    std::vector<Eigen::Vector2d>* kept) const {
  const double radius = field_.Reach() + travel;
  kept->clear();
  for (const Eigen::Vector2d& p : points_)
    if ((p - start.Translation()).squaredNorm() <= radius * radius) kept->push_back(p);
  EnergyFunction near(field_, *kept, sigma_, k_);
  near.parent_evaluations_ = parent_evaluations_ ? parent_evaluations_ : &evaluations_;
  return near;
}

double EnergyFunction::Evaluate(const Pose2d& pose) const {
  ++(parent_evaluations_ ? *parent_evaluations_ : evaluations_);
  const ExpTable& exp_table = Table();
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  // The sensor (LIDAR origin) in the pallet frame decides which faces are seen.
  const double sx = -(c * pose.x + s * pose.y), sy = s * pose.x - c * pose.y;
  const double inv_sigma = 1.0 / sigma_;
  const double cutoff = kCutoffSigmas * sigma_;
  double sum = 0.0;
  for (const Eigen::Vector2d& p : points_) {
    const double dx = p.x() - pose.x, dy = p.y() - pose.y;
    const double d = field_.VisibleDistance(c * dx + s * dy, -s * dx + c * dy, sx, sy);
    if (d < cutoff) sum += exp_table(d * inv_sigma);
  }
  return -sum / (k_ * sigma_);
}

}  // namespace palletdock
