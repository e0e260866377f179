#ifndef PALLETDOCK_CORE_LOCALIZE_ENERGY_FUNCTION_H_
#define PALLETDOCK_CORE_LOCALIZE_ENERGY_FUNCTION_H_

#include <Eigen/Core>
#include <vector>

#include "core/geometry/pose2d.h"
#include "core/localize/model_distance_field.h"

namespace palletdock {

// The energy of eq. (1): E(P) = -sum_i exp(-d_i / sigma) / (k sigma), d_i the
// distance of point i to the nearest visible model face at trial pose P.
// Lower is better. Not thread-safe (it counts its evaluations).
class EnergyFunction {
 public:
  // `field` and `points` (LIDAR frame) must outlive this object.
  EnergyFunction(const ModelDistanceField& field, const std::vector<Eigen::Vector2d>& points,
                 double sigma, double k);

  double Evaluate(const Pose2d& pose) const;

  // The same energy over only the points it can feel at the poses a local
  // minimisation from `start` visits while its origin stays within `travel`
  // of the start's: every other point lies beyond the model's distance
  // field at all of them and adds the same constant to every pose, so the
  // minimum is the one over all the points. The points are kept in `kept`
  // (it must outlive the result); evaluations count on this energy's count.
  EnergyFunction Near(const Pose2d& start, double travel, std::vector<Eigen::Vector2d>* kept) const;

  // Changes sigma (the genetic search works coarse to fine).
  void set_sigma(double sigma) { sigma_ = sigma; }
  double sigma() const { return sigma_; }
  long evaluations() const { return parent_evaluations_ ? *parent_evaluations_ : evaluations_; }

 private:
  const ModelDistanceField& field_;
  const std::vector<Eigen::Vector2d>& points_;
  double sigma_;
  double k_;
  mutable long evaluations_ = 0;
  long* parent_evaluations_ = nullptr;  // a Near() energy counts on its parent's
};

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_LOCALIZE_ENERGY_FUNCTION_H_
