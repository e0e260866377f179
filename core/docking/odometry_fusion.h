#ifndef PALLETDOCK_CORE_DOCKING_ODOMETRY_FUSION_H_
#define PALLETDOCK_CORE_DOCKING_ODOMETRY_FUSION_H_

#include <deque>
#include <limits>
#include <optional>
#include <string>

#include "core/common/option_range.h"
#include "core/geometry/pose2d.h"

namespace palletdock {

// How OdometryFusion blends fixes into odometry: declared once, here, with
// the docking session's defaults; DockingSessionOptions embeds it (and the
// docking simulation the session's options).
struct OdometryFusionOptions {
  // Share of each fix in the estimate's position (a constant-gain
  // complementary filter: fixes are noisy, odometry drifts slowly, so each
  // fix moves the estimate only part of the way).
  double position_gain = 0.3;
  static constexpr OptionRange kPositionGainRange = OptionRange::AboveUpTo(0, 1);
  // Heading is fused by an alpha-beta filter: the fix's share in the heading
  // and in an estimated odometry heading drift rate. Wheels slipping
  // differently make the odometry heading drift steadily (a constant rate),
  // which a plain blend would leave as a bias; 0 turns the rate off, the
  // default: over the Dock stream the forklift docked as well or better
  // without it, while a differential-drive truck whose heading drifts
  // faster gains from it (0.01: 95 % of the simulated mockup's dockings
  // within 10 mm / 0.5 deg against 76 % without; docs/accuracy.md).
  double heading_gain = 0.25;
  static constexpr OptionRange kHeadingGainRange = OptionRange::AboveUpTo(0, 1);
  // Also below heading_gain (IsValid): the rate must not follow the noise
  // faster than the heading itself does.
  double drift_gain = 0.0;
  static constexpr OptionRange kDriftGainRange = OptionRange::FromBelow(0, 1);
  // A fix whose pose differs from the prediction by more than these is taken
  // as a wrong match and ignored (a re-localization in its +-0.25 m window
  // locked onto something else: odometry drifts by centimetres between fixes).
  double max_position_jump = 0.15;  // m
  double max_heading_jump = 0.15;   // rad
  // Odometry kept for fixes that arrive late (the fit of a scan takes time,
  // a network delays it): a fix older than this is refused (seconds).
  double history = 5.0;

  bool IsValid(std::string* error) const;
};

// What became of a fix.
struct FixOutcome {
  enum class Kind { kApplied, kRejectedJump, kRejectedStale };
  Kind kind = Kind::kApplied;
  bool applied() const { return kind == Kind::kApplied; }
  // The fix against the estimate at the fix's stamp (fix minus prediction,
  // position in the odometry frame's axes).
  double dx = 0.0, dy = 0.0, dtheta = 0.0;
};

// The vehicle's pose estimate from odometry and occasional absolute fixes
// (re-localizations of the pallet), the one filter of the docking session
// and the docking simulation. The estimate is odometry mapped by a
// correction: estimate = correction * odometry. Every odometry reading is
// kept for `history` seconds with the correction in force then, so a fix of
// a scan taken at stamp s is compared with the estimate at s (odometry
// interpolated at s), not with the latest one: the truck moved on while the
// scan travelled and was fitted, and comparing it with the newer pose would
// pull the estimate back along the path by speed times latency. The fix's
// correction is then carried forward by the odometry since s.
//
// Stamps are seconds on the odometry clock and must not go backwards (a
// reading older than the last one is ignored).
class OdometryFusion {
 public:
  explicit OdometryFusion(const OdometryFusionOptions& options = {});

  // An odometry reading.
  void AddOdometry(double stamp, const Pose2d& odometry);

  // A fix: the vehicle's true pose (in the estimate's frame) at `stamp`.
  // `weight` >= 1 stands for that many fixes in one (the caller expected
  // them and all but this one were lost): each gain g becomes
  // 1 - (1 - g)^weight, what as many equal fixes would have moved the
  // estimate, so sparse fixes converge as a full rate of them would.
  FixOutcome ApplyFix(double stamp, const Pose2d& fix, double weight = 1.0);

  // The estimate at the latest odometry reading (the origin before any).
  Pose2d Estimate() const;
  // The odometry at `stamp`, interpolated between the readings about it;
  // nullopt before any reading or when `stamp` is outside the kept history
  // (more than a reading period past the latest also counts as outside).
  std::optional<Pose2d> OdometryAt(double stamp) const;
  // The estimate at `stamp` (correction then times odometry then), or
  // nullopt as OdometryAt.
  std::optional<Pose2d> EstimateAt(double stamp) const;

  bool has_odometry() const { return !history_.empty(); }
  double latest_stamp() const { return history_.empty() ? 0.0 : history_.back().stamp; }
  const Pose2d& correction() const { return correction_; }
  double drift_rate() const { return drift_rate_; }  // rad/s

 private:
  struct Entry {
    double stamp;
    Pose2d odometry;
    Pose2d correction;  // in force from this reading on
  };
  // Index of the last entry with stamp <= `stamp`, or -1.
  int EntryAtOrBefore(double stamp) const;

  OdometryFusionOptions options_;
  std::deque<Entry> history_;
  Pose2d correction_;
  double drift_rate_ = 0.0;
  std::optional<double> last_fix_stamp_;
  std::optional<double> first_stamp_;  // of the first reading
};

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_DOCKING_ODOMETRY_FUSION_H_
