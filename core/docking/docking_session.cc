#include "core/docking/docking_session.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <random>
#include <utility>

#include "core/docking/posture_prediction.h"
#include "core/planning/docking_goal.h"

namespace palletdock {
namespace {

// Re-localizations search this close around the predicted pallet: odometry
// between two of them drifts by centimetres, and a tight window keeps the
// search short and away from other pallets nearby.
constexpr double kRelocalizeRadius = 0.25;  // m
constexpr double kRelocalizeAngle = 0.25;   // rad
// A scan stamped further than this from the odometry of its arrival is taken
// to be on another clock: its fix is applied at the odometry of its arrival
// instead (what an unstamped scan gets).
constexpr double kMaxScanClockSkew = 1.0;  // s
// The most fixes one late or lone re-localization stands for.
constexpr double kMaxFixWeight = 4.0;

Pose2d PoseOf(const Posture& p) { return {p.x, p.y, p.theta}; }

Posture WithPose(const Pose2d& pose, double kappa) { return {pose.x, pose.y, pose.theta, kappa}; }

}  // namespace

std::uint64_t NextPathId() {
  static std::atomic<std::uint64_t> next{[] {
    std::random_device device;
    const std::uint64_t start = (static_cast<std::uint64_t>(device()) << 32) ^ device();
    return start == 0 ? 1 : start;
  }()};
  std::uint64_t id = next++;
  return id == 0 ? next++ : id;  // 0 means "no path"
}

DockingSession::DockingSession(const DockingSessionOptions& options, DockingSessionParams params)
    : options_(options),
      params_(std::move(params)),
      solver_([&] {
        PathSolverOptions solver = options.planner;
        solver.limits = params_.limits;
        return solver;
      }()),
      fusion_(options.fusion) {}

Posture DockingSession::Estimate() const { return WithPose(fusion_.Estimate(), odometry_.kappa); }

void DockingSession::SetState(DockingState state, DockEndCause cause, const std::string& reason,
                              double stamp, std::vector<DockingEvent>* out) {
  if (state == state_ && reason.empty()) return;
  state_ = state;
  if (finished()) {
    end_cause_ = cause;
    final_reason_ = reason;
  }
  out->push_back(
      DockingStateChange{state, finished() ? cause : DockEndCause::kNone, reason, stamp});
}

void DockingSession::OnOdometry(const Posture& odometry, double stamp, std::uint64_t sequence,
                                std::optional<double> command_delay,
                                std::vector<DockingEvent>* out) {
  odometry_ = odometry;
  odometry_stamp_ = stamp;
  has_odometry_ = true;
  fusion_.AddOdometry(stamp, PoseOf(odometry));
  if (waiting_ && ApplyLocalized(waiting_->first, waiting_->second, out)) waiting_.reset();
  DockingCommand command;
  command.sequence = sequence;
  command.stamp = stamp;
  const Posture estimate = Estimate();
  command.estimate = estimate;
  if (command_delay)  // smoothed: each delay has its network's jitter
    command_delay_ =
        command_delay_ == 0.0 ? *command_delay : 0.8 * command_delay_ + 0.2 * *command_delay;
  if (controller_ && !finished()) {
    // This command takes effect command_delay later, when the truck has
    // driven on with the commands before it: steer from where it will be.
    const Posture predicted =
        command_delay_ > 0.0 ? PredictAlongArc(estimate, last_speed_ * command_delay_) : estimate;
    controller_->set_speed_limit(NearSpeedLimit());
    const ControlCommand c = controller_->Update(predicted, stamp + command_delay_);
    last_speed_ = c.speed;
    remaining_ = c.remaining;
    command.curvature = c.curvature;
    command.speed = c.speed;
    command.lateral_error = c.lateral_error;
    command.heading_error = c.heading_error;
    command.remaining = c.remaining;
    if (c.state != state_) SetState(c.state, c.cause, c.reason, stamp, out);
  }
  command.state = state_;
  command.path_id = path_id();
  out->push_back(std::move(command));
}

std::optional<SessionLocalization> DockingSession::OnScan(LaserScan scan,
                                                          std::optional<double> scan_stamp) {
  if (finished() || localization_running_ || waiting_) return std::nullopt;
  const double stamp = scan_stamp.value_or(odometry_stamp_);
  SessionLocalization job;
  job.odometry_at_scan = odometry_;
  job.odometry_stamp_at_scan = odometry_stamp_;
  job.scan_stamp = stamp;
  job.scan_stamped = scan_stamp.has_value() && has_odometry_ &&
                     std::abs(stamp - odometry_stamp_) <= kMaxScanClockSkew;
  if (state_ == DockingState::kLocalizing) {
    // The truck stands until the first fit: its scans are averaged.
    initial_scans_.push_back(std::move(scan));
    if (static_cast<int>(initial_scans_.size()) < options_.initial_scans) return std::nullopt;
    job.initial = true;
    job.request.scans = std::move(initial_scans_);
    initial_scans_.clear();
    job.request.prior = params_.pallet_prior;
    job.request.search = params_.search;
  } else {
    const double period = remaining_ <= options_.near_distance ? options_.near_relocalize_period
                                                               : options_.relocalize_period;
    if (stamp - last_relocalization_stamp_ < period) return std::nullopt;
    // Where the pallet should be in this scan: the estimate at the scan and
    // the pallet believed in the odometry frame.
    const Pose2d sensor = Compose(PoseOf(Estimate()), params_.sensor_mounting);
    job.request.scans = {std::move(scan)};
    job.request.prior = Compose(sensor.Inverse(), *pallet_);
    job.request.only_face = pallet_face_;
    job.request.search = {kRelocalizeRadius, kRelocalizeAngle};
  }
  last_relocalization_stamp_ = stamp;
  localization_running_ = true;
  return job;
}

double DockingSession::FixWeight(double fix_stamp) const {
  // A server short of CPU refuses or delays fits: a fix after k of the
  // schedule's periods stands for the k - 1 that did not come (at most
  // kMaxFixWeight, so one bad fit moves the estimate at most that much).
  const double period = remaining_ <= options_.near_distance ? options_.near_relocalize_period
                                                             : options_.relocalize_period;
  if (!last_fix_stamp_ || !(period > 0.0)) return 1.0;
  return std::clamp((fix_stamp - *last_fix_stamp_) / period, 1.0, kMaxFixWeight);
}

double DockingSession::NearSpeedLimit() const {
  if (!controller_ || remaining_ > options_.near_distance || !last_fix_odometry_) return HUGE_VAL;
  // Straight-line travel: near the pallet the path is nearly straight, and
  // an under-estimate only slows the truck later.
  const double travel =
      std::hypot(odometry_.x - last_fix_odometry_->x, odometry_.y - last_fix_odometry_->y);
  const Path& path = controller_->reference();
  const double speed = controller_->velocity_profile().SpeedAt(path.Length() - remaining_);
  const double limit = std::max(speed, options_.controller.min_speed) * options_.near_max_fix_age;
  if (travel <= 0.5 * limit) return HUGE_VAL;
  const double share = std::clamp((limit - travel) / (0.5 * limit), 0.0, 1.0);
  return options_.controller.min_speed + share * (speed - options_.controller.min_speed);
}

void DockingSession::OnLocalizationRefused() { localization_running_ = false; }

void DockingSession::OnLocalized(const SessionLocalization& job,
                                 const StatusOr<LocalizeResult>& result,
                                 std::vector<DockingEvent>* out) {
  localization_running_ = false;
  if (finished()) return;
  if (!ApplyLocalized(job, result, out)) waiting_.emplace(job, result);
}

std::optional<Pose2d> DockingSession::OdometryAtScan(const SessionLocalization& job,
                                                     bool* wait) const {
  *wait = false;
  if (!job.scan_stamped) return fusion_.OdometryAt(job.odometry_stamp_at_scan);
  if (job.scan_stamp > fusion_.latest_stamp()) {
    *wait = true;  // the scan was sent before the odometry of its time
    return std::nullopt;
  }
  return fusion_.OdometryAt(job.scan_stamp);
}

bool DockingSession::ApplyLocalized(const SessionLocalization& job,
                                    const StatusOr<LocalizeResult>& result,
                                    std::vector<DockingEvent>* out) {
  bool wait = false;
  std::optional<Pose2d> odometry_vehicle = OdometryAtScan(job, &wait);
  if (wait) return false;
  const double fix_stamp = job.scan_stamped ? job.scan_stamp : job.odometry_stamp_at_scan;
  DockingLocalization report;
  report.initial = job.initial;
  report.scan_stamp = job.scan_stamp;
  report.result = result;
  const bool accepted = result.ok() && result->accepted && !result->pallets.empty();

  if (job.initial) {
    if (!accepted) {
      ++failed_initial_attempts_;
      const std::string reason = result.ok() ? result->reason : result.status().message();
      out->push_back(std::move(report));
      if (failed_initial_attempts_ >= options_.max_localize_attempts) {
        SetState(DockingState::kAborted, DockEndCause::kPalletNotFound,
                 "pallet not found after " + std::to_string(failed_initial_attempts_) +
                     " localizations: " + reason,
                 odometry_stamp_, out);
      }
      return true;
    }
    // The first fit defines the frame the plan is in: the odometry frame,
    // uncorrected (the truck stood while its scans were taken).
    const Pose2d vehicle = odometry_vehicle.value_or(PoseOf(job.odometry_at_scan));
    pallet_ = Compose(Compose(vehicle, params_.sensor_mounting), result->pallets.front().pose);
    pallet_face_ = result->pallets.front().entry_face;
    report.applied = true;
    report.pallet_in_odometry = *pallet_;
    last_fix_odometry_ = vehicle;
    last_fix_stamp_ = fix_stamp;
    out->push_back(std::move(report));
    StartFollowing(odometry_stamp_, out);
    return true;
  }
  report.pallet_in_odometry = *pallet_;
  if (accepted && odometry_vehicle) {  // else not found, or older than the history
    // A re-localization fixes the vehicle relative to the pallet, which stays
    // where the first fit put it; the fix is the vehicle's pose at the scan.
    const Pose2d fix = Compose(Compose(*pallet_, result->pallets.front().pose.Inverse()),
                               params_.sensor_mounting.Inverse());
    report.applied = fusion_.ApplyFix(fix_stamp, fix, FixWeight(fix_stamp)).applied();
    if (report.applied) {
      last_fix_odometry_ = *odometry_vehicle;
      last_fix_stamp_ = fix_stamp;
    }
  }
  out->push_back(std::move(report));
  return true;
}

void DockingSession::StartFollowing(double stamp, std::vector<DockingEvent>* out) {
  StatusOr<DockingGoal> goal = ComputeDockingGoal(*pallet_, options_.goal);
  if (!goal.ok()) {
    SetState(DockingState::kAborted, DockEndCause::kNoPath,
             "docking goal: " + goal.status().message(), stamp, out);
    return;
  }
  const Posture start = Estimate();
  StatusOr<Path> path = PlanDockingPath(solver_, start, *goal);
  if (!path.ok()) {
    SetState(DockingState::kAborted, DockEndCause::kNoPath,
             "no path to the pallet: " + path.status().message(), stamp, out);
    return;
  }
  PcSlidingOptions controller = options_.controller;
  controller.velocity = params_.velocity;
  controller.final_approach_distance = options_.goal.final_approach_length;
  if (params_.stopping_lag) controller.stopping_lead_time = *params_.stopping_lag;
  StatusOr<PcSlidingController> created = PcSlidingController::Create(*path, controller);
  if (!created.ok()) {
    SetState(DockingState::kAborted, DockEndCause::kNoPath,
             "controller: " + created.status().message(), stamp, out);
    return;
  }
  controller_.emplace(std::move(created).value());
  auto planned = std::make_shared<DockingPath>();
  planned->id = NextPathId();
  planned->path = std::move(path).value();
  planned->goal = goal->entry;
  planned->profile = controller_->velocity_profile();
  path_ = std::move(planned);
  out->push_back(DockingPathAnnouncement{path_});
  SetState(DockingState::kFollowing, DockEndCause::kNone, "", stamp, out);
}

void DockingSession::Resumed(std::vector<DockingEvent>* out) const {
  out->push_back(DockingStateChange{state_, end_cause_, finished() ? final_reason_ : "resumed",
                                    odometry_stamp_});
  if (path_) out->push_back(DockingPathAnnouncement{path_});
}

void DockingSession::Cancel(DockEndCause cause, const std::string& reason,
                            std::vector<DockingEvent>* out) {
  if (finished()) return;
  SetState(DockingState::kAborted, cause, "cancelled: " + reason, odometry_stamp_, out);
}

}  // namespace palletdock
