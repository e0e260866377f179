#include "core/localize/localizer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <mutex>

#include "core/common/random.h"
#include "core/localize/acceptance_check.h"
#include "core/localize/candidate_evaluation.h"
#include "core/localize/deviation_estimator.h"
#include "core/localize/distance_field_cache.h"
#include "core/localize/energy_function.h"
#include "core/localize/front_row_hypotheses.h"
#include "core/localize/genetic_search.h"
#include "core/localize/model_distance_field.h"
#include "core/localize/nelder_mead.h"
#include "core/localize/pose_refinement.h"
#include "core/localize/search_region.h"
#include "core/model/model_deviation.h"
#include "core/scan/scan_averaging.h"
#include "core/scan/scan_points.h"

namespace palletdock {
namespace {

// Grid of the distance field: 1 cm is well inside the basin of the final
// least-squares fit, which uses exact face distances.
constexpr double kFieldResolution = 0.01;
// Farther than this from every face a point adds nothing to the energy even
// at the coarse sigma, so the grid need not reach beyond it.
constexpr double kFieldMargin = 0.3;
bool SamePose(const PalletModel& model, const CandidateOptions& options, const Pose2d& a,
              const Pose2d& b) {
  for (const Pose2d& q : {b, model.EquivalentPose(b)}) {
    if (std::hypot(a.x - q.x, a.y - q.y) < options.distinct_position &&
        std::abs(AngleDifference(a.theta, q.theta)) < options.distinct_heading)
      return true;
  }
  return false;
}

// Footprint centre: two reports of one pallet share it whatever the origin.
Eigen::Vector2d FootprintCentre(const PalletModel& model, const Pose2d& pose) {
  return pose.Transform(
      {0.5 * (model.min_x() + model.max_x()), 0.5 * (model.min_y() + model.max_y())});
}

// Two reports of pallets that cannot both stand where they are: their
// footprints intersect, each shrunk by kFootprintInset (pallets side by side
// touch, and two fits of one pallet differ by centimetres). Separating-axis
// test of the two rectangles. A pose one row deep into a pallet, or one that
// straddles it and its neighbour, is one of two such reports; their centres
// lie farther apart than the half width that was the test before, and both
// were answered.
bool Overlaps(const PalletModel& model, const Pose2d& a, const Pose2d& b) {
  constexpr double kFootprintInset = 0.05;
  const double hx = 0.5 * model.Depth() - kFootprintInset;
  const double hy = 0.5 * model.Width() - kFootprintInset;
  if (hx <= 0.0 || hy <= 0.0) return false;
  const Eigen::Vector2d offset = FootprintCentre(model, b) - FootprintCentre(model, a);
  const Eigen::Vector2d axes[4] = {{std::cos(a.theta), std::sin(a.theta)},
                                   {-std::sin(a.theta), std::cos(a.theta)},
                                   {std::cos(b.theta), std::sin(b.theta)},
                                   {-std::sin(b.theta), std::cos(b.theta)}};
  for (const Eigen::Vector2d& n : axes) {
    // Each footprint's half extent along n, from its own axes.
    const double ra = hx * std::abs(n.dot(axes[0])) + hy * std::abs(n.dot(axes[1]));
    const double rb = hx * std::abs(n.dot(axes[2])) + hy * std::abs(n.dot(axes[3]));
    if (std::abs(n.dot(offset)) > ra + rb) return false;
  }
  return true;
}

// Distance from the prior to the pallet, whichever of its equivalent poses is nearer.
double DistanceToPrior(const PalletModel& model, const Pose2d& prior, const Pose2d& pose) {
  const Pose2d other = model.EquivalentPose(pose);
  return std::min(std::hypot(pose.x - prior.x, pose.y - prior.y),
                  std::hypot(other.x - prior.x, other.y - prior.y));
}

// Distance fields are costly to build (milliseconds, far more for a large
// client model) and the same for every request on one model, so they are
// kept in the shared cache (bounded in bytes); null when cancelled.
std::shared_ptr<const ModelDistanceField> FieldFor(const PalletModel& model,
                                                   const std::function<bool()>& cancelled) {
  return DistanceFieldCache::Shared().Get(model, kFieldResolution, kFieldMargin, cancelled);
}

// Turns the beams the filter removes into no-returns; returns how many
// returns it removed.
StatusOr<int> ApplyPointFilter(const PointFilter& filter, AveragedScan* scan) {
  StatusOr<std::vector<bool>> keep = filter.KeepBeams(*scan);
  if (!keep.ok()) return keep.status();
  if (keep->size() != scan->ranges.size())
    return Status::Internal("point filter returned " + std::to_string(keep->size()) +
                            " flags for " + std::to_string(scan->ranges.size()) + " beams");
  int removed = 0;
  scan->filtered.assign(scan->ranges.size(), false);
  scan->removed_ranges.assign(scan->ranges.size(), std::numeric_limits<double>::quiet_NaN());
  for (size_t i = 0; i < scan->ranges.size(); ++i) {
    if ((*keep)[i] || !scan->IsReturn(static_cast<int>(i))) continue;
    scan->removed_ranges[i] = scan->ranges[i];
    scan->ranges[i] = std::numeric_limits<double>::quiet_NaN();
    scan->return_count[i] = 0;
    scan->filtered[i] = true;
    ++removed;
  }
  return removed;
}

// The genetic search's first population: the paper's restarts of earlier
// rejected candidates (a few poses about each), then alternately poses
// Gaussian about the prior (the paper) and poses whose origin sits on a scan point
// (the origin is on the front face, which the scanner sees); in detection
// only the latter, at any heading.
std::vector<Pose2d> InitialPopulation(const SearchRegion& region, bool detection,
                                      const std::vector<Eigen::Vector2d>& positions,
                                      const std::vector<Pose2d>& restarts,
                                      const GeneticSearchOptions& options, Rng& rng) {
  const int population = options.population_size;
  std::vector<Pose2d> initial;
  initial.reserve(population);
  for (const Pose2d& r : restarts) {
    for (int k = 0; k < 3 && static_cast<int>(initial.size()) < population / 4; ++k) {
      initial.push_back({r.x + rng.Normal(0.0, 0.03), r.y + rng.Normal(0.0, 0.03),
                         r.theta + rng.Normal(0.0, 0.03)});
    }
  }
  while (static_cast<int>(initial.size()) < population) {
    const bool from_prior = !detection && initial.size() % 2 == 0;
    if (from_prior) {
      const double s_xy = options.prior_spread * region.radius;
      const double s_th = options.prior_spread * region.angle;
      initial.push_back({region.center.x + rng.Normal(0.0, s_xy),
                         region.center.y + rng.Normal(0.0, s_xy),
                         region.center.theta + rng.Normal(0.0, s_th)});
    } else {
      const Eigen::Vector2d& p = positions[rng.UniformIndex(positions.size())];
      const double theta = detection
                               ? rng.Uniform(-kPi, kPi)
                               : region.center.theta + rng.Uniform(-region.angle, region.angle);
      initial.push_back({p.x() + rng.Normal(0.0, 0.05), p.y() + rng.Normal(0.0, 0.05), theta});
    }
  }
  return initial;
}

// The points not on a visible face of any of the pallets. Points merely near
// one (a neighbour's block that a straddling pose matched within the
// acceptance distance) stay for the next search.
std::vector<ScanPoint> UnexplainedPoints(const std::vector<ScanPoint>& points,
                                         const std::vector<LocalizedPallet>& pallets,
                                         const ModelDistanceField& field,
                                         double explained_distance) {
  std::vector<ScanPoint> unexplained;
  for (const ScanPoint& p : points) {
    bool explained = false;
    for (const LocalizedPallet& pallet : pallets) {
      const Eigen::Vector2d q = pallet.pose.InverseTransform(p.position);
      const Eigen::Vector2d sensor = pallet.pose.InverseTransform(Eigen::Vector2d::Zero());
      explained = explained || field.VisibleDistance(q, sensor) < explained_distance;
    }
    if (!explained) unexplained.push_back(p);
  }
  return unexplained;
}

// Keeps the rejected candidate that came nearest to acceptance, so that a
// result with no pallet can show what was seen and why it was not taken.
void NoteRejected(const Pose2d& pose, const AcceptanceResult& acceptance,
                  const ModelDeviation& deviation, LocalizeResult* result,
                  const Rejection& rejection = {}) {
  std::optional<RejectedCandidate>& best = result->best_rejected;
  if (best && best->match_ratio >= acceptance.match_ratio) return;
  best = RejectedCandidate{};
  best->pose = pose;
  best->match_ratio = acceptance.match_ratio;
  best->blocks_matched = acceptance.BlocksMatched();
  best->deviation = deviation;
  const bool own = rejection.code != RejectionCode::kNone;
  best->code = own ? rejection.code : acceptance.code;
  if (best->code == RejectionCode::kApproachBlocked) best->obstruction = acceptance.obstruction;
  best->reason = own ? rejection.message : acceptance.reason;
}

Status Cancellation(long evaluations) {
  return Status::Cancelled("localization cancelled after " + std::to_string(evaluations) +
                           " energy evaluations");
}

// One localization: the state its search rounds share (docs/method.md,
// sections 3-7). A round is one genetic search with the front-row proposals
// and the test of every candidate; rounds go on after rejections (the
// paper's restarts), after a prior's window failed (one widened neighbour
// pass) and after an accepted pallet (detection looks for more).
// Where a run stands. Detection searches its region round after round;
// with a prior, a failed search of the window is followed by one search
// beside it, whose neighbours are explained away before the window is
// searched again.
enum class RunPhase {
  kSearching,           // the region: the window, or in detection the whole range
  kBesideTheWindow,     // the one search over the window widened by the pallet's reach
  kAfterTheNeighbours,  // the window again, the neighbours beside it explained away
  kDone,                // no round can find more
};

class LocalizeRun {
 public:
  LocalizeRun(const LocalizerOptions& options, const LocalizeRequest& request,
              const PalletModel& model, const AveragedScan& scan, const ModelDistanceField& field,
              const CancelCheck& cancelled, std::vector<ScanPoint> points, LocalizeResult* result)
      : options_(options),
        request_(request),
        model_(model),
        scan_(scan),
        field_(field),
        cancelled_(cancelled),
        result_(*result),
        diag_(result->diagnostics),
        detection_(!request.prior.has_value()),
        sigma_(options.EffectiveEnergySigma()),
        search_(options.genetic, options.nelder_mead),
        rng_(options.seed),
        remaining_(std::move(points)) {
    if (detection_) {
      region_ = {Pose2d{}, options_.max_detection_range, kPi};
    } else {
      region_ = {*request.prior, request.search.radius, request.search.angle};
      region_.center.theta = NormalizeAngle(region_.center.theta);
    }
    // The paper's case A with the neighbour just outside the window: its
    // points pull the search to the window's edge, where poses straddle both
    // pallets, and the target (often half hidden by the nearer neighbour) is
    // missed. After a failed search with a prior, one search over the window
    // widened by the pallet's reach finds such neighbours; they are not
    // answers, but their points are explained away before the window is
    // searched again.
    widened_ = {region_.center, region_.radius + model.BoundingRadius(), kPi};
    for (const ScanPoint& p : remaining_) region_positions_.push_back(p.position);
    // Fine energy over the whole region: compares accepted poses of one pallet.
    region_energy_ =
        std::make_unique<EnergyFunction>(field, region_positions_, sigma_, options.energy_k);
  }

  // Runs the rounds and puts the answer in the result.
  Status Run();

 private:
  // What a round's candidate test came to.
  struct RoundState {
    std::vector<LocalizedPallet> neighbours;  // accepted in the widened window only
    bool found = false;
    double found_distance = std::numeric_limits<double>::infinity();
  };
  // The energies of one round over the points not yet explained (they
  // refer to the point lists, which live as long as they do).
  struct RoundEnergies {
    std::vector<Eigen::Vector2d> positions;
    std::vector<Eigen::Vector2d> thinned;
    std::unique_ptr<EnergyFunction> coarse;
    std::unique_ptr<EnergyFunction> fine;
  };

  bool AttemptsLeft() const {
    // Detection that has found a pallet looks for more until one search
    // finds none: each further round costs a genetic search.
    const int allowed = detection_ && !result_.pallets.empty() ? 1 : options_.max_attempts;
    return failures_ < allowed;
  }
  long Evaluations(const RoundEnergies& e) const {
    return diag_.energy_evaluations + e.coarse->evaluations() + e.fine->evaluations();
  }
  bool Stopped(const RoundEnergies& e) const { return cancelled_ && cancelled_(Evaluations(e)); }

  std::unique_ptr<RoundEnergies> MakeEnergies() const;
  Status Round();
  Status Candidates(const RoundEnergies& e, std::vector<Pose2d>* optima, int* from_search);
  Status TestCandidate(const RoundEnergies& e, const Pose2d& optimum, RoundState* round);
  Pose2d MinimizeNear(const EnergyFunction& energy, const Pose2d& start, double step_scale) const;
  void Admit(const LocalizedPallet& pallet, RoundState* round);
  // After a round: the next phase, failures, explaining away. False when
  // the rounds are over.
  bool AfterRound(RoundState& round);
  void Answer();

  const LocalizerOptions& options_;
  const LocalizeRequest& request_;
  const PalletModel& model_;
  const AveragedScan& scan_;
  const ModelDistanceField& field_;
  const CancelCheck& cancelled_;
  LocalizeResult& result_;
  LocalizeDiagnostics& diag_;
  const bool detection_;
  const double sigma_;
  const GeneticSearch search_;
  Rng rng_;
  SearchRegion region_;
  SearchRegion widened_;
  std::vector<Eigen::Vector2d> region_positions_;
  std::unique_ptr<EnergyFunction> region_energy_;
  std::vector<ScanPoint> remaining_;       // points not explained by an accepted pallet
  std::vector<LocalizedPallet> doubtful_;  // accepted, but with systematic misfits
  std::vector<Pose2d> restarts_;           // the paper's shifted poses of rejected candidates
  std::vector<Pose2d> window_restarts_;    // kept for the window's search after the widened one
  std::vector<Pose2d> proposed_;           // front-row hypotheses tested so far
  Rejection last_rejection_{RejectionCode::kNoCandidate, "no candidate pose found"};
  RunPhase phase_ = RunPhase::kSearching;
  int failures_ = 0;
};

std::unique_ptr<LocalizeRun::RoundEnergies> LocalizeRun::MakeEnergies() const {
  auto e = std::make_unique<RoundEnergies>();
  std::vector<Eigen::Vector2d>& positions = e->positions;
  positions.reserve(remaining_.size());
  for (const ScanPoint& p : remaining_) positions.push_back(p.position);
  // The coarse energy cannot tell points closer than half its sigma apart,
  // so the genetic search runs on points thinned to that spacing (in beam
  // order); Nelder-Mead and the fit use them all.
  const double coarse_sigma = sigma_ * options_.coarse_sigma_factor;
  std::vector<Eigen::Vector2d>& thinned = e->thinned;
  for (const Eigen::Vector2d& p : positions) {
    if (thinned.empty() || (p - thinned.back()).norm() >= 0.5 * coarse_sigma) thinned.push_back(p);
  }
  e->coarse = std::make_unique<EnergyFunction>(field_, thinned, coarse_sigma, options_.energy_k);
  e->fine = std::make_unique<EnergyFunction>(field_, positions, sigma_, options_.energy_k);
  return e;
}

// Nelder-Mead on `energy` from `start`, over only the points it can feel
// (EnergyFunction::Near): the same minimum at a fraction of the cost, a
// detection region holding several times the points of one pallet's
// neighbourhood.
Pose2d LocalizeRun::MinimizeNear(const EnergyFunction& energy, const Pose2d& start,
                                 double step_scale) const {
  std::vector<Eigen::Vector2d> near;
  return NelderMeadMinimize(energy.Near(start, kLocalSearchTravel, &near), start,
                            options_.nelder_mead, step_scale)
      .pose;
}

Status LocalizeRun::Run() {
  while (AttemptsLeft() &&
         static_cast<int>(result_.pallets.size()) < options_.candidates.max_pallets) {
    if (static_cast<int>(remaining_.size()) < options_.acceptance.min_visible_points) break;
    if (cancelled_ && cancelled_(diag_.energy_evaluations))
      return Cancellation(diag_.energy_evaluations);
    PALLETDOCK_RETURN_IF_ERROR(Round());
    if (phase_ == RunPhase::kDone) break;
  }
  Answer();
  return Status::Ok();
}

// The genetic search's distinct optima, best first, then the poses the
// model's front-row pattern proposes in the scan; the genetic search alone is
// drawn to walls and racks when a real pallet's rear rows are off its
// drawing. Proposals are brought into the fine energy's basin on the coarse
// energy first.
Status LocalizeRun::Candidates(const RoundEnergies& e, std::vector<Pose2d>* optima,
                               int* from_search) {
  const SearchRegion& attempt_region = phase_ == RunPhase::kBesideTheWindow ? widened_ : region_;
  std::vector<Pose2d> initial =
      InitialPopulation(attempt_region, detection_, e.positions, restarts_, options_.genetic, rng_);
  restarts_.clear();
  std::function<bool()> search_stop;
  if (cancelled_) search_stop = [&] { return Stopped(e); };
  GeneticSearchSummary summary =
      search_.Run(*e.coarse, attempt_region, std::move(initial), rng_, search_stop);
  if (summary.stopped) return Cancellation(Evaluations(e));
  ++diag_.attempts;
  diag_.generations += summary.generations;

  for (const Individual& ind : summary.population) {
    if (static_cast<int>(optima->size()) >= options_.max_candidates) break;
    bool seen = false;
    for (const Pose2d& o : *optima)
      seen = seen || SamePose(model_, options_.candidates, ind.pose, o);
    if (!seen) optima->push_back(ind.pose);
  }
  *from_search = static_cast<int>(optima->size());
  // The clusters' centres sit behind the faces by a share of a block, so
  // the pattern is matched loosely: the candidates are tested anyway.
  for (const Pose2d& h :
       FrontRowHypotheses(model_, remaining_, scan_.geometry.angle_increment,
                          2.0 * options_.acceptance.match_distance, options_.max_hypotheses)) {
    if (!detection_ && !attempt_region.Contains(h)) continue;
    // A later round sees the same pattern again where nothing was accepted.
    if (std::any_of(proposed_.begin(), proposed_.end(),
                    [&](const Pose2d& p) { return SamePose(model_, options_.candidates, p, h); }))
      continue;
    if (Stopped(e)) return Cancellation(Evaluations(e));
    proposed_.push_back(h);
    optima->push_back(MinimizeNear(*e.coarse, h, 1.0));
  }
  return Status::Ok();
}

Status LocalizeRun::TestCandidate(const RoundEnergies& e, const Pose2d& optimum,
                                  RoundState* round) {
  ++diag_.candidates_tested;
  const Pose2d start = model_.CanonicalPose(MinimizeNear(*e.fine, optimum, 0.5));
  const CandidateEvaluator evaluator(model_, options_, scan_, remaining_);
  CandidateEvaluation c = evaluator.Evaluate(start);
  if (c.outcome == CandidateOutcome::kFarFromAcceptance) {
    const AcceptanceResult& before = c.acceptance;
    last_rejection_ = {before.code, before.reason};
    NoteRejected(start, before, c.deviation, &result_);
    restarts_.push_back(
        {start.x + before.centroid_offset.x(), start.y + before.centroid_offset.y(), start.theta});
    return Status::Ok();
  }
  const PoseFit& fit = c.fit;
  const Pose2d& pose = c.pose;
  AcceptanceResult& acceptance = c.acceptance;
  const ModelDeviation& deviation = c.deviation;
  const bool in_region =
      detection_ || region_.Contains(pose) || region_.Contains(model_.EquivalentPose(pose));
  const bool in_attempt_region =
      in_region || (phase_ == RunPhase::kBesideTheWindow && widened_.Contains(pose));
  if (!acceptance.accepted || !fit.covariance_ok || !in_attempt_region) {
    last_rejection_ = !acceptance.accepted ? Rejection{acceptance.code, acceptance.reason}
                      : !in_region
                          ? Rejection{RejectionCode::kOutsideSearchWindow,
                                      "best fit lies outside the search window"}
                          : Rejection{RejectionCode::kDegenerateFit,
                                      "the fit does not determine the pose (degenerate view)"};
    NoteRejected(pose, acceptance, deviation, &result_, last_rejection_);
    if (phase_ != RunPhase::kBesideTheWindow)
      restarts_.push_back({pose.x + acceptance.centroid_offset.x(),
                           pose.y + acceptance.centroid_offset.y(), pose.theta});
    return Status::Ok();
  }
  LocalizedPallet pallet;
  pallet.pose = pose;
  pallet.covariance = fit.covariance;
  pallet.match_ratio = acceptance.match_ratio;
  pallet.energy = region_energy_->Evaluate(pose);
  pallet.points_fitted = fit.points_fitted;
  pallet.variance_factor = fit.variance_factor;
  pallet.deviation = deviation;
  pallet.blocks_matched = acceptance.BlocksMatched();
  if (!in_region) {
    // A neighbour beside the window (only the widened pass gets here).
    if (fit.variance_factor <= options_.acceptance.max_variance_factor &&
        std::none_of(round->neighbours.begin(), round->neighbours.end(),
                     [&](const LocalizedPallet& n) { return Overlaps(model_, n.pose, pose); }))
      round->neighbours.push_back(pallet);
    return Status::Ok();
  }
  if (options_.uncertainty.monte_carlo) {
    Rng mc_rng(Rng::Derive(options_.seed, 1000 + result_.pallets.size()));
    std::function<bool()> stop = [&] { return Stopped(e); };
    const PalletModel row_model = evaluator.RowModel(deviation);
    const PoseRefinement refinement(row_model, options_.refinement, scan_.geometry,
                                    &options_.deviation, &deviation);
    pallet.monte_carlo_covariance = refinement.MonteCarloCovariance(
        remaining_, fit, options_.uncertainty.monte_carlo_samples, mc_rng, stop);
    if (!pallet.monte_carlo_covariance) return Cancellation(Evaluations(e));
  }
  // Residuals much larger than the sensor model allows mean a pose that
  // passes the acceptance distance with systematic misfits, typically one
  // straddling two neighbouring pallets. It is kept in reserve while the
  // search goes on, and answered only if nothing fits cleanly: a real pallet
  // that is worn or off its model then still gets an answer.
  if (fit.variance_factor > options_.acceptance.max_variance_factor) {
    last_rejection_ = {RejectionCode::kSystematicMisfit,
                       "only poses with systematic misfits found"};
    doubtful_.push_back(pallet);
    restarts_.push_back({pose.x + acceptance.centroid_offset.x(),
                         pose.y + acceptance.centroid_offset.y(), pose.theta});
    return Status::Ok();
  }
  Admit(pallet, round);
  return Status::Ok();
}

// Of two poses of one pallet, the one whose ray cast finds more of the
// returns it predicts; on a tie the one that explains the region's points
// better. One pose may straddle the pallet and its neighbour, or sit a column
// over with a wall or a neighbour's blocks as its outer column. The energy, a
// sum over the region's points, favoured such a pose on real scans because
// more points lie within its reach; the ray cast did not (real EUR pallets
// beside a wall: match ratio 0.90 at the pallet, 0.84 a column over).
bool Preferred(const LocalizedPallet& a, const LocalizedPallet& b) {
  if (a.match_ratio != b.match_ratio) return a.match_ratio > b.match_ratio;
  return a.energy < b.energy;
}

// Two accepted poses of one pallet: the preferred one stays.
void LocalizeRun::Admit(const LocalizedPallet& pallet, RoundState* round) {
  auto overlapping =
      std::find_if(result_.pallets.begin(), result_.pallets.end(),
                   [&](const LocalizedPallet& p) { return Overlaps(model_, p.pose, pallet.pose); });
  if (overlapping != result_.pallets.end()) {
    if (!Preferred(pallet, *overlapping)) return;
    *overlapping = pallet;
  } else {
    result_.pallets.push_back(pallet);
  }
  round->found = true;
  if (!detection_)
    round->found_distance =
        std::min(round->found_distance, DistanceToPrior(model_, *request_.prior, pallet.pose));
}

Status LocalizeRun::Round() {
  const std::unique_ptr<RoundEnergies> energies = MakeEnergies();
  const RoundEnergies& e = *energies;
  std::vector<Pose2d> optima;
  int from_search = 0;
  PALLETDOCK_RETURN_IF_ERROR(Candidates(e, &optima, &from_search));
  RoundState round;
  for (size_t k = 0; k < optima.size(); ++k) {
    const Pose2d& optimum = optima[k];
    if (static_cast<int>(k) >= from_search &&
        std::any_of(optima.begin(), optima.begin() + k, [&](const Pose2d& o) {
          return SamePose(model_, options_.candidates, optimum, o);
        }))
      continue;
    // With a prior only the accepted pallet nearest to it is the answer:
    // candidates no nearer than one already accepted need no test.
    if (!detection_ && phase_ != RunPhase::kBesideTheWindow &&
        DistanceToPrior(model_, *request_.prior, optimum) >= round.found_distance)
      continue;
    if (Stopped(e)) return Cancellation(Evaluations(e));
    PALLETDOCK_RETURN_IF_ERROR(TestCandidate(e, optimum, &round));
  }
  diag_.energy_evaluations += e.coarse->evaluations() + e.fine->evaluations();
  if (!AfterRound(round)) phase_ = RunPhase::kDone;
  return Status::Ok();
}

bool LocalizeRun::AfterRound(RoundState& round) {
  if (phase_ == RunPhase::kBesideTheWindow) {
    phase_ = RunPhase::kAfterTheNeighbours;
    std::vector<ScanPoint> unexplained = UnexplainedPoints(remaining_, round.neighbours, field_,
                                                           options_.candidates.explained_distance);
    remaining_.swap(unexplained);
    restarts_.swap(window_restarts_);
    if (!round.found) return true;  // the widened pass is no failure of the window's search
  } else if (!round.found && !detection_ && phase_ == RunPhase::kSearching &&
             failures_ + 1 < options_.max_attempts) {
    // Detection has no window to look beside.
    ++failures_;
    phase_ = RunPhase::kBesideTheWindow;
    window_restarts_.swap(restarts_);
    return true;
  }
  if (!round.found) {
    ++failures_;
    return true;
  }
  // Explain away the accepted pallets' points and look again, but only where
  // another pallet could still be: in detection anywhere, with a prior only
  // nearer to the prior than the nearest pallet found so far.
  std::vector<ScanPoint> unexplained = UnexplainedPoints(remaining_, result_.pallets, field_,
                                                         options_.candidates.explained_distance);
  remaining_.swap(unexplained);
  if (!detection_) {
    double nearest = std::numeric_limits<double>::infinity();
    for (const LocalizedPallet& p : result_.pallets)
      nearest = std::min(nearest, DistanceToPrior(model_, *request_.prior, p.pose));
    const std::vector<ScanPoint> closer =
        CropToCircle(remaining_, request_.prior->Translation(), nearest);
    if (static_cast<int>(closer.size()) < options_.acceptance.min_visible_points) return false;
  }
  // A search that found a pallet is no failure; the next one looks for more.
  return true;
}

// The reserve, preferred first, where nothing clean stands; then the
// pallets in the order of the answer.
void LocalizeRun::Answer() {
  std::stable_sort(doubtful_.begin(), doubtful_.end(), Preferred);
  std::vector<LocalizedPallet>& pallets = result_.pallets;
  for (const LocalizedPallet& d : doubtful_) {
    if (!detection_ && !pallets.empty()) break;
    const bool overlaps =
        std::any_of(pallets.begin(), pallets.end(),
                    [&](const LocalizedPallet& p) { return Overlaps(model_, p.pose, d.pose); });
    if (!overlaps) pallets.push_back(d);
  }
  if (detection_) {
    std::stable_sort(pallets.begin(), pallets.end(),
                     [](const LocalizedPallet& a, const LocalizedPallet& b) {
                       return a.match_ratio > b.match_ratio;
                     });
  } else {
    std::stable_sort(pallets.begin(), pallets.end(),
                     [&](const LocalizedPallet& a, const LocalizedPallet& b) {
                       return DistanceToPrior(model_, *request_.prior, a.pose) <
                              DistanceToPrior(model_, *request_.prior, b.pose);
                     });
  }
  if (pallets.empty()) {
    result_.reason = "no pallet accepted: " +
                     (result_.best_rejected ? "the best candidate: " + result_.best_rejected->reason
                                            : last_rejection_.message);
  } else {
    result_.best_rejected.reset();
  }
}

// One entry face's localization of a pallet: the model drawn in that face's
// frame (PalletModel::FaceView), so the pose is the face's entry pose.
struct FaceLocalization {
  EntryFace face = EntryFace::kShort;
  Pose2d frame;                     // the face's entry frame in the model frame
  std::optional<Pose2d> prior;      // the request's prior as this face's entry pose
  std::optional<PalletModel> view;  // the model drawn in the face's frame
  LocalizeResult result;
};

// The pallet's pose in the model's own frame, from an entry pose.
Pose2d ModelPose(const Pose2d& entry_pose, const Pose2d& frame) {
  return Compose(entry_pose, frame.Inverse());
}

// How much a rejected candidate says about the scene: a pallet that is there
// (blocked, then no entry in view) over one that is not, then the match.
int RejectionRank(const RejectedCandidate& c) {
  switch (VerdictOfRejection(c.code)) {
    case LocalizeVerdict::kBlocked:
      return 2;
    case LocalizeVerdict::kNoEntryInView:
      return 1;
    default:
      return 0;
  }
}

// The faces' answers as one: every pallet once, at the first of its faces
// (in the order the model declares them) that passed the acceptance test, so
// a site orders a model's entry_faces as it prefers them; with none, the
// most telling rejected candidate.
LocalizeResult MergeFaces(const PalletModel& model, std::vector<FaceLocalization>& faces,
                          int max_pallets) {
  const std::optional<Pose2d>& prior = faces.front().prior;
  LocalizeResult merged;
  std::vector<Pose2d> model_poses;
  for (FaceLocalization& f : faces) {
    for (LocalizedPallet& pallet : f.result.pallets) {
      pallet.entry_face = f.face;
      const Pose2d in_model = ModelPose(pallet.pose, f.frame);
      size_t k = 0;
      while (k < model_poses.size() && !Overlaps(model, model_poses[k], in_model)) ++k;
      // A pallet already reported at an earlier face keeps it.
      if (k == model_poses.size()) {
        merged.pallets.push_back(std::move(pallet));
        model_poses.push_back(in_model);
      }
    }
    if (f.result.best_rejected) {
      f.result.best_rejected->entry_face = f.face;
      const RejectedCandidate& c = *f.result.best_rejected;
      const std::optional<RejectedCandidate>& best = merged.best_rejected;
      if (!best || RejectionRank(c) > RejectionRank(*best) ||
          (RejectionRank(c) == RejectionRank(*best) && c.match_ratio > best->match_ratio)) {
        merged.best_rejected = c;
        merged.reason = f.result.reason;
      }
    }
    if (merged.reason.empty()) merged.reason = f.result.reason;
    LocalizeDiagnostics& d = merged.diagnostics;
    const LocalizeDiagnostics& fd = f.result.diagnostics;
    d.attempts += fd.attempts;
    d.generations += fd.generations;
    // Each face's search counts on from the one before (the cancel check
    // sees one rising count): the last is the total.
    d.energy_evaluations = std::max(d.energy_evaluations, fd.energy_evaluations);
    d.candidates_tested += fd.candidates_tested;
  }
  if (prior) {
    // Nearest the prior first: each face's pallets measured from the prior
    // as that face's entry pose.
    auto distance = [&](const LocalizedPallet& p) {
      for (const FaceLocalization& f : faces)
        if (f.face == p.entry_face && f.view) return DistanceToPrior(*f.view, *f.prior, p.pose);
      return std::numeric_limits<double>::infinity();
    };
    std::stable_sort(merged.pallets.begin(), merged.pallets.end(),
                     [&](const LocalizedPallet& a, const LocalizedPallet& b) {
                       return distance(a) < distance(b);
                     });
  } else {
    std::stable_sort(merged.pallets.begin(), merged.pallets.end(),
                     [](const LocalizedPallet& a, const LocalizedPallet& b) {
                       return a.match_ratio > b.match_ratio;
                     });
  }
  if (static_cast<int>(merged.pallets.size()) > max_pallets) merged.pallets.resize(max_pallets);
  if (!merged.pallets.empty()) merged.best_rejected.reset();
  return merged;
}

}  // namespace

size_t DistanceFieldBytes(const PalletModel& model) {
  return ModelDistanceField::BytesFor(model, kFieldResolution, kFieldMargin);
}

bool DistanceFieldCached(const PalletModel& model) {
  return DistanceFieldCache::Shared().Contains(model, kFieldResolution, kFieldMargin);
}

Localizer::Localizer(const LocalizerOptions& options) : options_(options) {
  std::string error;
  if (!options_.IsValid(&error)) options_error_ = "localizer options: " + error;
}

StatusOr<LocalizeResult> Localizer::Localize(const LocalizeRequest& request,
                                             const PalletModel& model,
                                             const CancelCheck& cancelled) const {
  PALLETDOCK_RETURN_IF_ERROR(options_status());
  PALLETDOCK_RETURN_IF_ERROR(ValidateLocalizeRequest(request));
  return LocalizeChecked(request, model, cancelled);
}

StatusOr<LocalizeResult> Localizer::Localize(const ValidatedLocalizeRequest& request,
                                             const PalletModel& model,
                                             const CancelCheck& cancelled) const {
  return LocalizeChecked(*request, model, cancelled);
}

StatusOr<LocalizeResult> Localizer::LocalizeChecked(const LocalizeRequest& request,
                                                    const PalletModel& model,
                                                    const CancelCheck& cancelled) const {
  const auto started = std::chrono::steady_clock::now();
  // Checked in every build (an assert would vanish in release builds and let
  // invalid options run): the error names the option.
  if (!options_error_.empty()) return Status::InvalidArgument(options_error_);
  if (cancelled && cancelled(0)) return Cancellation(0);
  // The gate against mixed-pixel flicker must not cut into the scanner's own
  // noise, or a noisier scanner's averages would lose their tails.
  ScanAveragingOptions averaging = options_.averaging;
  averaging.outlier_gate = std::max(averaging.outlier_gate, 4.0 * options_.range_sigma);
  StatusOr<AveragedScan> averaged = AverageScans(request.scans, averaging);
  if (!averaged.ok()) return averaged.status();
  AveragedScan& scan = *averaged;
  int removed = 0;
  if (request.point_filter) {
    StatusOr<int> filtered = ApplyPointFilter(*request.point_filter, &scan);
    if (!filtered.ok()) return filtered.status();
    removed = *filtered;
  }

  LocalizeResult result;
  LocalizeDiagnostics& diag = result.diagnostics;
  diag.scans = static_cast<int>(request.scans.size());
  diag.beams = scan.geometry.beam_count;
  const std::vector<ScanPoint> all_points = ToPoints(scan, options_.range_sigma);
  diag.points = static_cast<int>(all_points.size());
  diag.points_removed_by_filter = removed;
  if (request.point_filter) diag.filter_use = FilterUse::kApplied;
  if (request.only_face && !model.HasEntryFace(*request.only_face))
    return Status::InvalidArgument("entry_face: model '" + model.name() +
                                   "' is not entered at its '" +
                                   std::string(EntryFaceName(*request.only_face)) + "' face");
  std::vector<EntryFace> searched;
  for (const EntryFace face : model.entry_faces())
    if (!request.only_face || face == *request.only_face) searched.push_back(face);
  // A prior is the expected entry pose, of whichever face the caller
  // expects: every face is searched around it, in the same points.
  const std::vector<ScanPoint> points =
      request.prior ? CropToCircle(all_points, request.prior->Translation(),
                                   request.search.radius + model.BoundingRadius())
                    : CropToRange(all_points, options_.max_detection_range);
  diag.points_in_region = static_cast<int>(points.size());

  auto finish = [&]() {
    diag.elapsed_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    result.accepted = !result.pallets.empty();
    if (result.accepted) result.reason.clear();
    result.verdict = result.accepted        ? LocalizeVerdict::kPickable
                     : result.best_rejected ? VerdictOfRejection(result.best_rejected->code)
                                            : LocalizeVerdict::kNothingFound;
    return result;
  };
  if (diag.points_in_region < options_.acceptance.min_visible_points) {
    result.reason = "only " + std::to_string(diag.points_in_region) +
                    " scan points in the search region: nothing there to fit";
    return finish();
  }
  // Each face a fork may enter is searched for with the model drawn in its
  // frame; the answers are merged, every pallet reported at one face. A
  // pallet one face has found cleanly is reported at that face whatever the
  // later faces find, so its points are explained away before the next
  // face's search: the later faces look only at what is left.
  std::vector<FaceLocalization> faces;
  std::vector<ScanPoint> face_points = points;
  for (const EntryFace face : searched) {
    FaceLocalization& f = faces.emplace_back();
    f.face = face;
    f.frame = model.EntryFrame(f.face);
    f.prior = request.prior;
    f.view = model.FaceView(f.face);
    const PalletModel& view = *f.view;
    const std::shared_ptr<const ModelDistanceField> field =
        FieldFor(view, cancelled ? std::function<bool()>([&cancelled] { return cancelled(0); })
                                 : std::function<bool()>());
    if (!field) return Cancellation(0);
    f.result.diagnostics = diag;
    for (const FaceLocalization& before : faces)
      f.result.diagnostics.energy_evaluations = std::max(
          f.result.diagnostics.energy_evaluations, before.result.diagnostics.energy_evaluations);
    // In detection a later face's retry round repeats the first face's: the
    // retry re-seeds the search with the rejected candidates' shifted poses
    // (the paper's case C), and a pose's energy does not depend on the face
    // it is written for, so the first face's retry has searched there.
    LocalizerOptions face_options = options_;
    if (!request.prior && faces.size() > 1)
      face_options.max_attempts = std::min(options_.max_attempts, options_.later_face_attempts);
    LocalizeRun run(face_options, request, view, scan, *field, cancelled, face_points, &f.result);
    PALLETDOCK_RETURN_IF_ERROR(run.Run());
    std::vector<LocalizedPallet> clean;
    for (const LocalizedPallet& p : f.result.pallets)
      if (p.variance_factor <= options_.acceptance.max_variance_factor) clean.push_back(p);
    if (!clean.empty())
      face_points =
          UnexplainedPoints(face_points, clean, *field, options_.candidates.explained_distance);
  }
  LocalizeResult merged = MergeFaces(model, faces, options_.candidates.max_pallets);
  result.pallets = std::move(merged.pallets);
  result.best_rejected = std::move(merged.best_rejected);
  result.reason = std::move(merged.reason);
  diag.attempts = merged.diagnostics.attempts;
  diag.generations = merged.diagnostics.generations;
  diag.energy_evaluations = merged.diagnostics.energy_evaluations;
  diag.candidates_tested = merged.diagnostics.candidates_tested;
  return finish();
}

}  // namespace palletdock
