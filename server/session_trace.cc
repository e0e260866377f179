#include "server/session_trace.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <utility>
#include <variant>

#include "core/localize/localize_verdict.h"
#include "core/localize/point_filter.h"
#include "core/model/entry_face.h"

namespace palletdock::server {
namespace {

// Estimates closer than this to the last kept one are not kept: a standing
// truck adds nothing to the drawing.
constexpr double kMinTrajectoryStep = 0.01;  // m
// docs/api.md: "the 3-sigma position ellipse" (localize --plot draws the same).
constexpr double kEllipseSigmas = 3.0;
// The path's sample spacing, as DockResponse.path has it (docs/api.md).
constexpr double kPathSampleStep = 0.05;  // m

// Every `stride`-th element of `points`, so that at most `cap` remain
// (the last one always kept).
std::vector<Eigen::Vector2d> Thinned(const std::vector<Eigen::Vector2d>& points, size_t cap) {
  if (points.size() <= cap) return points;
  const size_t stride = (points.size() + cap - 2) / (cap - 1);
  std::vector<Eigen::Vector2d> kept;
  for (size_t i = 0; i < points.size(); i += stride) kept.push_back(points[i]);
  if (kept.size() < cap) kept.push_back(points.back());
  return kept;
}

// The returns of `scan` within `reach` of `centre`.
std::vector<Eigen::Vector2d> ScanReturns(const LaserScan& scan, const Eigen::Vector2d& centre,
                                         double reach) {
  std::vector<Eigen::Vector2d> points;
  for (int i = 0; i < static_cast<int>(scan.ranges.size()); ++i) {
    if (!scan.IsReturn(i)) continue;
    const double a = scan.BeamAngle(i), r = scan.ranges[i];
    const Eigen::Vector2d p(r * std::cos(a), r * std::sin(a));
    if ((p - centre).norm() <= reach) points.push_back(p);
  }
  return points;
}

}  // namespace

double WallSeconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

SessionTrace::SessionTrace(std::string truck_id, std::string model, bool camera,
                           std::shared_ptr<const PalletModel> pallet_model)
    : truck_id_(std::move(truck_id)), model_(std::move(pallet_model)) {
  view_.truck_id = truck_id_;
  view_.model = std::move(model);
  view_.camera = camera;
  view_.state = DockingStateName(DockingState::kLocalizing);
  view_.started = view_.updated = WallSeconds();
  AddEvent("started", "");
}

void SessionTrace::AddEvent(const std::string& kind, const std::string& detail) {
  view_.updated = WallSeconds();
  if (view_.events.size() >= kMaxEvents) view_.events.pop_front();
  view_.events.push_back({view_.updated, truck_id_, kind, view_.state, detail});
}

void SessionTrace::OnEvent(const DockingStateChange& change) {
  // A state repeated without an end (a resumed stream's) is no event.
  if (change.state == state_ && change.cause == DockEndCause::kNone) return;
  state_ = change.state;
  view_.state = DockingStateName(change.state);
  view_.cause = DockEndCauseName(change.cause);
  view_.reason = change.reason;
  // Docked or aborted, the truck stands: the last command's speed is not
  // what it does now.
  if (IsFinal(state_)) view_.speed = 0.0;
  AddEvent("state", change.reason);
}

void SessionTrace::OnEvent(const DockingLocalization& localization) {
  if (!localization.pallet_in_odometry) return;
  view_.pallet = *localization.pallet_in_odometry;
  view_.pallet_outline = ModelOutline(*model_, *view_.pallet);
}

void SessionTrace::OnEvent(const DockingPathAnnouncement& announcement) {
  if (!announcement.path) return;
  const Path& path = announcement.path->path;
  // Sampled as the truck is sent it (every 5 cm), but never more points
  // than the drawing keeps.
  const double step =
      std::max(kPathSampleStep, path.Length() / static_cast<double>(kMaxPathPoints - 1));
  std::vector<Eigen::Vector2d> points;
  for (const PathSample& sample : path.Sample(step))
    points.emplace_back(sample.posture.x, sample.posture.y);
  view_.path = Thinned(points, kMaxPathPoints);
}

void SessionTrace::OnEvent(const DockingCommand& command) {
  const Eigen::Vector2d position(command.estimate.x, command.estimate.y);
  view_.estimate = command.estimate.pose();
  view_.speed = IsFinal(state_) ? 0.0 : command.speed;
  view_.remaining = command.remaining;
  view_.lateral_error = command.lateral_error;
  if (commands_++ % trajectory_stride_ != 0) return;
  std::vector<Eigen::Vector2d>& t = view_.trajectory;
  if (!t.empty() && (t.back() - position).norm() < kMinTrajectoryStep) return;
  if (t.size() >= kMaxTrajectoryPoints) {  // keep the whole drive, at half the density
    std::vector<Eigen::Vector2d> half;
    for (size_t i = 0; i < t.size(); i += 2) half.push_back(t[i]);
    t.swap(half);
    trajectory_stride_ *= 2;
  }
  t.push_back(position);
}

void SessionTrace::Record(const std::vector<DockingEvent>& events) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (const DockingEvent& event : events) std::visit([this](const auto& e) { OnEvent(e); }, event);
}

void SessionTrace::Localized(bool initial, const LocalizeRequest& request,
                             const StatusOr<LocalizeResult>& result) {
  LocalizationView l;
  l.time = WallSeconds();
  l.initial = initial;
  l.prior = request.prior;
  l.window = request.search;
  ModelDeviation deviation;
  if (!result.ok()) {
    l.reason = result.status().message();
  } else {
    const LocalizeResult& r = *result;
    l.accepted = r.accepted && !r.pallets.empty();
    // As the Localize RPC reports it (ResultToProto): pickable exactly when
    // a pallet was accepted.
    const LocalizeVerdict verdict = l.accepted ? LocalizeVerdict::kPickable
                                    : r.verdict == LocalizeVerdict::kPickable
                                        ? LocalizeVerdict::kNothingFound
                                        : r.verdict;
    l.verdict = std::string(LocalizeVerdictName(verdict));
    l.reason = r.reason;
    l.vision = FilterUseName(r.diagnostics.filter_use);
    l.vision_fallback_reason = r.diagnostics.filter_fallback_reason;
    l.seconds = r.diagnostics.elapsed_seconds;
    l.points_in_region = r.diagnostics.points_in_region;
    if (l.accepted) {
      l.pose = r.pallets.front().pose;
      l.entry_face = std::string(EntryFaceName(r.pallets.front().entry_face));
      l.match_ratio = r.pallets.front().match_ratio;
      deviation = r.pallets.front().deviation;
      l.ellipse =
          PositionEllipse(r.pallets.front().covariance.topLeftCorner<2, 2>(), kEllipseSigmas);
    } else if (r.best_rejected) {
      l.pose = r.best_rejected->pose;
      l.entry_face = std::string(EntryFaceName(r.best_rejected->entry_face));
      l.obstruction = r.best_rejected->obstruction;
      l.match_ratio = r.best_rejected->match_ratio;
      deviation = r.best_rejected->deviation;
      if (l.reason.empty()) l.reason = r.best_rejected->reason;
    }
  }
  std::lock_guard<std::mutex> lock(mutex_);
  ++view_.localizations;
  if (l.accepted) ++view_.localizations_accepted;
  view_.updated = l.time;
  view_.last_localization = std::move(l);
  last_scan_ = request.scans.empty() ? LaserScan() : request.scans.back();
  last_deviation_ = deviation;
}

void SessionTrace::Draw(const LaserScan& scan, const ModelDeviation& deviation,
                        TruckView* view) const {
  if (!view->last_localization) return;
  LocalizationView& l = *view->last_localization;
  if (l.pose) {  // drawn as localize --plot draws it: the model with the fit's deviation
    StatusOr<PalletModel> drawn = WithDeviation(*model_, deviation);
    l.outline = ModelOutline(drawn.ok() ? *drawn : *model_, *l.pose);
  }
  // The pallet with its surroundings and the search window (as localize --plot).
  const Eigen::Vector2d centre = l.pose    ? l.pose->Translation()
                                 : l.prior ? l.prior->Translation()
                                           : Eigen::Vector2d::Zero();
  const double reach = model_->BoundingRadius() + l.window.radius + 0.6;
  l.points = Thinned(ScanReturns(scan, centre, reach), kMaxScanPoints);
}

void SessionTrace::Parked() {
  std::lock_guard<std::mutex> lock(mutex_);
  view_.parked = true;
  AddEvent("parked", "stream broke");
}

void SessionTrace::Resumed() {
  std::lock_guard<std::mutex> lock(mutex_);
  view_.parked = false;
  AddEvent("resumed", "");
}

void SessionTrace::Ended(SessionDrop why) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (view_.ended) return;
  view_.ended = true;
  view_.dropped = why;
  view_.parked = false;
  view_.speed = 0.0;
  // A docking that ended by itself has its state event already.
  if (const char* text = SessionDropText(why); text[0] != '\0') AddEvent("ended", text);
}

TruckView SessionTrace::View() const {
  TruckView view;
  LaserScan scan;
  ModelDeviation deviation;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    view = view_;
    scan = last_scan_;
    deviation = last_deviation_;
  }
  Draw(scan, deviation, &view);
  return view;
}

}  // namespace palletdock::server
