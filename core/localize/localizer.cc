#include "core/localize/localizer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <mutex>

#include "core/common/random.h"
#include "core/localize/acceptance_test.h"
#include "core/localize/distance_field_cache.h"
#include "core/localize/energy_function.h"
#include "core/localize/front_row_hypotheses.h"
#include "core/localize/genetic_search.h"
#include "core/localize/model_distance_field.h"
#include "core/localize/nelder_mead.h"
#include "core/localize/pose_refinement.h"
#include "core/localize/deviation_estimator.h"
#include "core/model/model_deviation.h"
#include "core/localize/search_region.h"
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
// Trial poses closer than this are the same optimum.
constexpr double kDistinctPosition = 0.10;
constexpr double kDistinctHeading = 0.10;
// Farthest a prior may be from the sensor; beyond it no scanner sees a pallet.
constexpr double kMaxPriorDistance = 100.0;
constexpr double kMaxSearchRadius = 20.0;
// Candidates whose match ratio before the fit is below this share of the
// acceptance threshold are rejected without fitting.
constexpr double kMinRatioToFit = 0.6;
// A point this close to a visible face of an accepted pallet is its point.
constexpr double kExplainedDistance = 0.015;
// Step of the block-size nuisance (share of the drawing's size).
constexpr double kBlockShrinkStep = 0.1;
// Most pallets reported by one detection.
constexpr int kMaxPallets = 8;

bool SamePose(const PalletModel& model, const Pose2d& a, const Pose2d& b) {
  for (const Pose2d& q : {b, model.EquivalentPose(b)}) {
    if (std::hypot(a.x - q.x, a.y - q.y) < kDistinctPosition &&
        std::abs(AngleDifference(a.theta, q.theta)) < kDistinctHeading)
      return true;
  }
  return false;
}

// Footprint centre: two reports of one pallet share it whatever the origin.
Eigen::Vector2d FootprintCentre(const PalletModel& model, const Pose2d& pose) {
  return pose.Transform(
      {0.5 * (model.min_x() + model.max_x()), 0.5 * (model.min_y() + model.max_y())});
}

bool Overlaps(const PalletModel& model, const Pose2d& a, const Pose2d& b) {
  const double min_extent = std::min(model.Depth(), model.Width());
  return (FootprintCentre(model, a) - FootprintCentre(model, b)).norm() < 0.5 * min_extent;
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
                                         const ModelDistanceField& field) {
  std::vector<ScanPoint> unexplained;
  for (const ScanPoint& p : points) {
    bool explained = false;
    for (const LocalizedPallet& pallet : pallets) {
      const Eigen::Vector2d q = pallet.pose.InverseTransform(p.position);
      const Eigen::Vector2d sensor = pallet.pose.InverseTransform(Eigen::Vector2d::Zero());
      explained = explained || field.VisibleDistance(q, sensor) < kExplainedDistance;
    }
    if (!explained) unexplained.push_back(p);
  }
  return unexplained;
}

// Keeps the rejected candidate that came nearest to acceptance, so that a
// result with no pallet can show what was seen and why it was not taken.
void NoteRejected(const Pose2d& pose, const AcceptanceResult& acceptance,
                  const ModelDeviation& deviation, LocalizeResult* result,
                  const std::string& reason = "") {
  std::optional<RejectedCandidate>& best = result->best_rejected;
  if (best && best->match_ratio >= acceptance.match_ratio) return;
  best = RejectedCandidate{};
  best->pose = pose;
  best->match_ratio = acceptance.match_ratio;
  best->blocks_matched = acceptance.BlocksMatched();
  best->deviation = deviation;
  best->reason = reason.empty() ? acceptance.reason : reason;
}

}  // namespace

size_t DistanceFieldBytes(const PalletModel& model) {
  return ModelDistanceField::BytesFor(model, kFieldResolution, kFieldMargin);
}

bool DistanceFieldCached(const PalletModel& model) {
  return DistanceFieldCache::Shared().Contains(model, kFieldResolution, kFieldMargin);
}

Status ValidateLocalizeRequest(const LocalizeRequest& request) {
  if (Status s = ValidateScanSet(request.scans); !s.ok()) return s;
  return ValidatePriorAndSearch(request.prior, request.search);
}

Status ValidatePriorAndSearch(const std::optional<Pose2d>& prior, const SearchWindow& search) {
  const LocalizeRequest request{{}, prior, search, nullptr};
  if (request.prior) {
    const Pose2d& p = *request.prior;
    if (!std::isfinite(p.x) || std::abs(p.x) > kMaxPriorDistance)
      return Status::InvalidArgument("prior.x: must be finite and within 100 m of the sensor");
    if (!std::isfinite(p.y) || std::abs(p.y) > kMaxPriorDistance)
      return Status::InvalidArgument("prior.y: must be finite and within 100 m of the sensor");
    if (!std::isfinite(p.theta)) return Status::InvalidArgument("prior.theta: must be finite");
  }
  if (!std::isfinite(request.search.radius) || request.search.radius <= 0.0 ||
      request.search.radius > kMaxSearchRadius)
    return Status::InvalidArgument("search.radius: must be in (0, 20] m");
  if (!std::isfinite(request.search.angle) || request.search.angle <= 0.0 ||
      request.search.angle > kPi + 1e-9)
    return Status::InvalidArgument("search.angle: must be in (0, pi] rad");
  return Status::Ok();
}

Localizer::Localizer(const LocalizerOptions& options) : options_(options) {
  std::string error;
  assert(options_.IsValid(&error));
}

StatusOr<LocalizeResult> Localizer::Localize(const LocalizeRequest& request,
                                             const PalletModel& model,
                                             const CancelCheck& cancelled) const {
  const auto started = std::chrono::steady_clock::now();
  if (Status s = ValidateLocalizeRequest(request); !s.ok()) return s;
  auto cancellation = [](long evaluations) {
    return Status::Cancelled("localization cancelled after " + std::to_string(evaluations) +
                             " energy evaluations");
  };
  if (cancelled && cancelled(0)) return cancellation(0);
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

  const bool detection = !request.prior.has_value();
  SearchRegion region;
  std::vector<ScanPoint> points;
  if (detection) {
    region = {Pose2d{}, options_.max_detection_range, kPi};
    points = CropToRange(all_points, options_.max_detection_range);
  } else {
    region = {*request.prior, request.search.radius, request.search.angle};
    region.center.theta = NormalizeAngle(region.center.theta);
    points = CropToCircle(all_points, request.prior->Translation(),
                          request.search.radius + model.BoundingRadius());
  }
  diag.points_in_region = static_cast<int>(points.size());

  auto finish = [&]() {
    diag.elapsed_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    result.accepted = !result.pallets.empty();
    if (result.accepted) result.reason.clear();
    return result;
  };
  if (static_cast<int>(points.size()) < options_.acceptance.min_visible_points) {
    result.reason = "only " + std::to_string(points.size()) +
                    " scan points in the search region: nothing there to fit";
    return finish();
  }

  const std::shared_ptr<const ModelDistanceField> field =
      FieldFor(model, cancelled ? std::function<bool()>([&cancelled] { return cancelled(0); })
                                : std::function<bool()>());
  if (!field) return cancellation(0);
  const double sigma = options_.EffectiveEnergySigma();
  const GeneticSearch search(options_.genetic, options_.nelder_mead);
  Rng rng(options_.seed);

  std::vector<Eigen::Vector2d> region_positions;
  for (const ScanPoint& p : points) region_positions.push_back(p.position);
  // Fine energy over the whole region: compares accepted poses of one pallet.
  const EnergyFunction region_energy(*field, region_positions, sigma, options_.energy_k);
  std::vector<ScanPoint> remaining = points;  // points not explained by an accepted pallet
  std::vector<LocalizedPallet> doubtful;      // accepted, but with systematic misfits
  std::vector<Pose2d> restarts;               // the paper's shifted poses of rejected candidates
  std::string last_reason = "no candidate pose found";
  // The paper's case A with the neighbour just outside the window: its points
  // pull the search to the window's edge, where poses straddle both pallets,
  // and the target (often half hidden by the nearer neighbour) is missed.
  // After a failed search with a prior, one search over the window widened
  // by the pallet's reach finds such neighbours; they are not answers, but
  // their points are explained away before the window is searched again.
  const SearchRegion widened{region.center, region.radius + model.BoundingRadius(), kPi};
  bool neighbour_pass_done = detection;  // detection has no window to look beside
  bool neighbour_pass = false;
  std::vector<Pose2d> window_restarts;  // kept for the window's search after the widened one
  std::vector<Pose2d> proposed;         // front-row hypotheses tested so far
  int failures = 0;
  // Detection that has found a pallet looks for more until one search finds
  // none: each further round costs a genetic search.
  auto attempts_left = [&] {
    const int allowed = detection && !result.pallets.empty() ? 1 : options_.max_attempts;
    return failures < allowed;
  };
  while (attempts_left() && static_cast<int>(result.pallets.size()) < kMaxPallets) {
    const SearchRegion& attempt_region = neighbour_pass ? widened : region;
    std::vector<LocalizedPallet> neighbours;  // accepted in the widened window only
    if (static_cast<int>(remaining.size()) < options_.acceptance.min_visible_points) break;
    if (cancelled && cancelled(diag.energy_evaluations))
      return cancellation(diag.energy_evaluations);
    std::vector<Eigen::Vector2d> positions;
    positions.reserve(remaining.size());
    for (const ScanPoint& p : remaining) positions.push_back(p.position);
    // The coarse energy cannot tell points closer than half its sigma apart,
    // so the genetic search runs on points thinned to that spacing (in beam
    // order); Nelder-Mead and the fit use them all.
    const double coarse_sigma = sigma * options_.coarse_sigma_factor;
    std::vector<Eigen::Vector2d> thinned;
    for (const Eigen::Vector2d& p : positions) {
      if (thinned.empty() || (p - thinned.back()).norm() >= 0.5 * coarse_sigma)
        thinned.push_back(p);
    }
    EnergyFunction coarse(*field, thinned, coarse_sigma, options_.energy_k);
    EnergyFunction energy(*field, positions, sigma, options_.energy_k);

    std::vector<Pose2d> initial =
        InitialPopulation(attempt_region, detection, positions, restarts, options_.genetic, rng);
    restarts.clear();
    auto evaluations = [&] {
      return diag.energy_evaluations + coarse.evaluations() + energy.evaluations();
    };
    auto stop = [&] { return cancelled && cancelled(evaluations()); };
    std::function<bool()> search_stop;
    if (cancelled) search_stop = stop;
    GeneticSearchSummary summary =
        search.Run(coarse, attempt_region, std::move(initial), rng, search_stop);
    if (summary.stopped) return cancellation(evaluations());
    ++diag.attempts;
    diag.generations += summary.generations;

    // Distinct optima of the final population, best first.
    std::vector<Pose2d> optima;
    for (const Individual& ind : summary.population) {
      if (static_cast<int>(optima.size()) >= options_.max_candidates) break;
      bool seen = false;
      for (const Pose2d& o : optima) seen = seen || SamePose(model, ind.pose, o);
      if (!seen) optima.push_back(ind.pose);
    }

    // Poses proposed by the model's front-row pattern in the scan join the
    // search's optima; the genetic search alone is drawn to walls and racks
    // when a real pallet's rear rows are off its drawing. They are
    // brought into the fine energy's basin on the coarse energy first.
    const int from_search = static_cast<int>(optima.size());
    // The clusters' centres sit behind the faces by a share of a block, so
    // the pattern is matched loosely: the candidates are tested anyway.
    for (const Pose2d& h : FrontRowHypotheses(model, remaining, scan.geometry.angle_increment,
                                              2.0 * options_.acceptance.match_distance,
                                              options_.max_hypotheses)) {
      if (!detection && !attempt_region.Contains(h)) continue;
      // A later round sees the same pattern again where nothing was accepted.
      if (std::any_of(proposed.begin(), proposed.end(),
                      [&](const Pose2d& p) { return SamePose(model, p, h); }))
        continue;
      if (stop()) return cancellation(evaluations());
      proposed.push_back(h);
      optima.push_back(NelderMeadMinimize(coarse, h, options_.nelder_mead).pose);
    }

    bool found = false;
    double found_distance = std::numeric_limits<double>::infinity();
    for (size_t k = 0; k < optima.size(); ++k) {
      const Pose2d& optimum = optima[k];
      if (static_cast<int>(k) >= from_search &&
          std::any_of(optima.begin(), optima.begin() + k,
                      [&](const Pose2d& o) { return SamePose(model, optimum, o); }))
        continue;
      // With a prior only the accepted pallet nearest to it is the answer:
      // candidates no nearer than one already accepted need no test.
      if (!detection && !neighbour_pass &&
          DistanceToPrior(model, *request.prior, optimum) >= found_distance)
        continue;
      if (stop()) return cancellation(evaluations());
      ++diag.candidates_tested;
      const NelderMeadResult polished =
          NelderMeadMinimize(energy, optimum, options_.nelder_mead, 0.5);
      const Pose2d start = model.CanonicalPose(polished.pose);
      // The real pallet's rows where this pose's points put them, within
      // their bounds; the test and the fit then hold the real pallet to the
      // model it actually is.
      ModelDeviation deviation = EstimateDeviation(
          model, start, remaining, options_.acceptance.match_distance, options_.deviation);
      const StatusOr<PalletModel> offset_model = WithDeviation(model, deviation);
      PalletModel seen_model = offset_model.ok() ? *offset_model : model;
      // The fit moves a right pose by millimetres only, so a pose far from
      // acceptance before it is not worth fitting.
      const AcceptanceResult before =
          TestAcceptance(seen_model, start, scan, options_.acceptance);
      if (!before.accepted &&
          before.match_ratio < kMinRatioToFit * options_.acceptance.min_match_ratio) {
        last_reason = before.reason;
        NoteRejected(start, before, deviation, &result);
        restarts.push_back({start.x + before.centroid_offset.x(),
                            start.y + before.centroid_offset.y(), start.theta});
        continue;
      }
      const PoseRefinement refinement(seen_model, options_.refinement, scan.geometry);
      const PoseFit fit = refinement.Fit(remaining, start);
      const Pose2d pose = fit.points_fitted > 0 ? fit.pose : start;
      AcceptanceResult acceptance = TestAcceptance(seen_model, pose, scan, options_.acceptance);
      // Real blocks are often smaller than drawn (worn, chamfered, a smaller
      // section): a near miss is tested again with the blocks shrunk, within
      // the bound, the nearest size that passes kept.
      const double near_miss = kMinRatioToFit * options_.acceptance.min_match_ratio;
      for (double shrink = kBlockShrinkStep;
           !acceptance.accepted && acceptance.match_ratio >= near_miss && options_.deviation.enabled &&
           shrink <= options_.deviation.max_block_shrink + 1e-9;
           shrink += kBlockShrinkStep) {
        ModelDeviation smaller = deviation;
        smaller.block_scale = -shrink;
        StatusOr<PalletModel> shrunk = WithDeviation(model, smaller);
        if (!shrunk.ok()) break;
        AcceptanceResult retest = TestAcceptance(*shrunk, pose, scan, options_.acceptance);
        if (!retest.accepted) continue;
        deviation = smaller;
        seen_model = *shrunk;
        acceptance = retest;
      }
      const bool in_region =
          detection || region.Contains(pose) || region.Contains(model.EquivalentPose(pose));
      const bool in_attempt_region = in_region || (neighbour_pass && widened.Contains(pose));
      if (!acceptance.accepted || !fit.covariance_ok || !in_attempt_region) {
        last_reason = !acceptance.accepted ? acceptance.reason
                      : !in_region         ? "best fit lies outside the search window"
                                   : "the fit does not determine the pose (degenerate view)";
        NoteRejected(pose, acceptance, deviation, &result, last_reason);
        if (!neighbour_pass)
          restarts.push_back({pose.x + acceptance.centroid_offset.x(),
                              pose.y + acceptance.centroid_offset.y(), pose.theta});
        continue;
      }
      LocalizedPallet pallet;
      pallet.pose = pose;
      pallet.covariance = fit.covariance;
      pallet.match_ratio = acceptance.match_ratio;
      pallet.energy = region_energy.Evaluate(pose);
      pallet.points_fitted = fit.points_fitted;
      pallet.variance_factor = fit.variance_factor;
      pallet.deviation = deviation;
      pallet.blocks_matched = acceptance.BlocksMatched();
      if (!in_region) {
        // A neighbour beside the window (only the widened pass gets here).
        if (fit.variance_factor <= options_.acceptance.max_variance_factor &&
            std::none_of(neighbours.begin(), neighbours.end(),
                         [&](const LocalizedPallet& n) { return Overlaps(model, n.pose, pose); }))
          neighbours.push_back(pallet);
        continue;
      }
      if (options_.uncertainty.monte_carlo) {
        Rng mc_rng(Rng::Derive(options_.seed, 1000 + result.pallets.size()));
        pallet.monte_carlo_covariance = refinement.MonteCarloCovariance(
            remaining, fit, options_.uncertainty.monte_carlo_samples, mc_rng, stop);
        if (!pallet.monte_carlo_covariance) return cancellation(evaluations());
      }
      // Residuals much larger than the sensor model allows mean a pose that
      // passes the acceptance distance with systematic misfits, typically one
      // straddling two neighbouring pallets. It is kept in reserve while the
      // search goes on, and answered only if nothing fits cleanly: a real
      // pallet that is worn or off its model then still gets an answer.
      if (fit.variance_factor > options_.acceptance.max_variance_factor) {
        last_reason = "only poses with systematic misfits found";
        doubtful.push_back(pallet);
        restarts.push_back({pose.x + acceptance.centroid_offset.x(),
                            pose.y + acceptance.centroid_offset.y(), pose.theta});
        continue;
      }
      // Two accepted poses of one pallet (one may straddle it and its
      // neighbour, matching blocks of both within the acceptance distance):
      // the one that explains the region's points better stays.
      auto overlapping =
          std::find_if(result.pallets.begin(), result.pallets.end(),
                       [&](const LocalizedPallet& p) { return Overlaps(model, p.pose, pose); });
      if (overlapping != result.pallets.end()) {
        if (pallet.energy >= overlapping->energy) continue;
        *overlapping = pallet;
      } else {
        result.pallets.push_back(pallet);
      }
      found = true;
      if (!detection)
        found_distance = std::min(found_distance, DistanceToPrior(model, *request.prior, pose));
    }
    diag.energy_evaluations += coarse.evaluations() + energy.evaluations();

    if (neighbour_pass) {
      neighbour_pass = false;
      std::vector<ScanPoint> unexplained = UnexplainedPoints(remaining, neighbours, *field);
      remaining.swap(unexplained);
      restarts.swap(window_restarts);
      if (!found) continue;  // the widened pass is no failure of the window's search
    } else if (!found && !neighbour_pass_done && failures + 1 < options_.max_attempts) {
      ++failures;
      neighbour_pass = neighbour_pass_done = true;
      window_restarts.swap(restarts);
      continue;
    }
    if (!found) {
      ++failures;
      continue;
    }
    // Explain away the accepted pallets' points and look again, but only where
    // another pallet could still be: in detection anywhere, with a prior only
    // nearer to the prior than the nearest pallet found so far.
    std::vector<ScanPoint> unexplained = UnexplainedPoints(remaining, result.pallets, *field);
    remaining.swap(unexplained);
    if (!detection) {
      double nearest = std::numeric_limits<double>::infinity();
      for (const LocalizedPallet& p : result.pallets)
        nearest = std::min(nearest, DistanceToPrior(model, *request.prior, p.pose));
      const std::vector<ScanPoint> closer =
          CropToCircle(remaining, request.prior->Translation(), nearest);
      if (static_cast<int>(closer.size()) < options_.acceptance.min_visible_points) break;
    }
    // A search that found a pallet is no failure; the next one looks for more.
  }

  // The reserve, best explained first, where nothing clean stands.
  std::stable_sort(
      doubtful.begin(), doubtful.end(),
      [](const LocalizedPallet& a, const LocalizedPallet& b) { return a.energy < b.energy; });
  for (const LocalizedPallet& d : doubtful) {
    if (!detection && !result.pallets.empty()) break;
    const bool overlaps =
        std::any_of(result.pallets.begin(), result.pallets.end(),
                    [&](const LocalizedPallet& p) { return Overlaps(model, p.pose, d.pose); });
    if (!overlaps) result.pallets.push_back(d);
  }
  if (detection) {
    std::stable_sort(result.pallets.begin(), result.pallets.end(),
                     [](const LocalizedPallet& a, const LocalizedPallet& b) {
                       return a.match_ratio > b.match_ratio;
                     });
  } else {
    std::stable_sort(result.pallets.begin(), result.pallets.end(),
                     [&](const LocalizedPallet& a, const LocalizedPallet& b) {
                       return DistanceToPrior(model, *request.prior, a.pose) <
                              DistanceToPrior(model, *request.prior, b.pose);
                     });
  }
  if (result.pallets.empty()) {
    result.reason = "no pallet accepted: " +
                    (result.best_rejected ? "the best candidate: " + result.best_rejected->reason
                                          : last_reason);
  } else {
    result.best_rejected.reset();
  }
  return finish();
}

}  // namespace palletdock
