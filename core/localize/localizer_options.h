#ifndef PALLETDOCK_CORE_LOCALIZE_LOCALIZER_OPTIONS_H_
#define PALLETDOCK_CORE_LOCALIZE_LOCALIZER_OPTIONS_H_

#include <cstdint>
#include <string>

#include "core/common/option_range.h"
#include "core/scan/scan_averaging.h"

namespace palletdock {

// Real-coded genetic search (Ballester & Carter 2003) over (x, y, theta).
struct GeneticSearchOptions {
  int population_size = 48;
  int max_generations = 40;
  // Matings per generation; each yields two parent-centric children.
  int matings_per_generation = 12;
  // Parent-centric normal crossover spread: child = N(parent, |p1 - p2| / eta).
  double pnx_eta = 2.0;
  // Stop when the best energy has not improved by `stall_tolerance` (relative)
  // for this many generations.
  int stall_generations = 15;
  double stall_tolerance = 1e-4;
  // With a prior the initial population is Gaussian about it with these
  // standard deviations as fractions of the search window (the paper's use of a prior).
  double prior_spread = 0.5;
  // Replacement: a child competes with the most similar of this many random
  // members (restricted tournament, keeps several optima); 0 = replace the
  // worst member (plain steady state, converges faster to one optimum).
  int replacement_window = 12;
  // Nelder-Mead runs on this many of the best children of each generation.
  int local_searches_per_generation = 1;

  bool IsValid(std::string* error) const;
};

// Nelder-Mead simplex refinement (Nelder & Mead 1965).
struct NelderMeadOptions {
  int max_iterations = 80;
  double initial_step_xy = 0.02;     // metres
  double initial_step_theta = 0.02;  // radians
  double energy_tolerance = 1e-6;    // relative spread of the simplex values

  bool IsValid(std::string* error) const;
};

// Final robust least-squares fit of point-to-model distances (Ceres).
struct RefinementOptions {
  // Points farther than this from the model at the search optimum are not
  // part of the fit: they belong to something else.
  double association_distance = 0.05;
  // Huber loss scale, in standard deviations of a point's distance.
  double huber_scale = 2.5;
  int max_iterations = 30;
  // Standard uncertainty of where a block behind the front row stands
  // against the model (metres). Those blocks are nailed by hand within about
  // 2 cm of their mark (the per-block offsets of DeviationOptions, which real
  // scans showed; a uniform +-2 cm has this deviation). Their faces and face
  // ends are observed to this on top of the sensor's own uncertainty: held to
  // millimetres, a rear block 2 cm off its mark turned single real frames
  // 2-3 deg, and which of its ends were in view decided the heading. The
  // front row, which the forks meet and which defines the pose, keeps the
  // sensor's uncertainty alone. 0 holds every block to the drawing.
  double block_position_sigma = 0.012;
  // Standard uncertainty of where a block's face ends (metres), on top of
  // the beam gap: a used block's corners are rounded and splintered by a few
  // millimetres, and a beam grazing a corner returns a mix of corner and
  // background. Held to the gap alone, the front row's six face ends fixed
  // the heading of single real frames 2-3 deg apart.
  double face_end_sigma = 0.006;
  // The reported covariance marginalises the pallet's geometry deviations
  // (docs/method.md section 6): the width scale and the row offsets with
  // priors uniform over DeviationOptions' bounds, each block behind the
  // front row with block_position_sigma, shared by every observation of
  // that block. The fit that gave the pose holds them as estimated, so on a
  // worn pallet the covariance held to the sensor alone was 15 times too
  // small in variance (mean NEES 214 on simulated worn pallets). False:
  // the covariance of the pose with the model taken as exact.
  bool marginalize_deviations = true;

  bool IsValid(std::string* error) const;
};

// The paper's ray-cast acceptance test (docs/method.md).
struct AcceptanceOptions {
  double match_distance = 0.03;   // "3 cm", at the front face
  double min_match_ratio = 0.80;  // "80 %"
  // The match distance grows by this much per metre of depth into the
  // pallet (0.02: 3 cm at the front face, 4.1 cm at a EUR pallet's middle
  // row, 5.2 cm at its rear row). The front face, which the forks meet and
  // which fixes the pose, is held to the paper's gate; the rows behind it
  // stand where a real pallet's builder nailed them, are seen only through
  // the fork openings, and sit at the far end of the pose's lever arm. With
  // the other real-scan rules, on the real PDT development scans 0.02 found
  // 162 of 170 pallets and 0.03 163, but 0.03 accepted 2 of 300 simulated
  // pallets among boxes 35-60 cm off (a box hiding part of the pallet and
  // the rear rows matched a column over), 0.02 none; docs/accuracy.md.
  double match_distance_per_depth = 0.02;
  // The front face must be seen within this angle of its normal (degrees):
  // beyond it the face the forks enter is edge-on to the sensor, and what
  // the pose matches is the pallet's side (a EUR pallet seen along its
  // 1.2 m side fits the 0.8 m front turned by 90 deg) or a wall along a
  // column of blocks. Real pallets were found at up to 71 deg.
  double max_front_incidence_deg = 75.0;
  // Every block of the front row in view must be matched: a real pallet's
  // front row, which the forks meet, shows all of its blocks the beams reach,
  // while two boxes or a wall piece match only some of them.
  bool whole_front_row = true;
  // With whole_front_row, a front block hidden behind nearer returns does
  // not excuse itself: the face the forks enter must be seen whole. On the
  // real PDT development scans every pallet found showed its whole front
  // row; the poses that did not were one column of blocks, matched along a
  // wall or a rack with the rest of the "front" behind nearer returns.
  bool front_row_unhidden = true;
  // Blocks behind the front row that must match (two simulated points each,
  // over the blocks behind): a pallet seen through its fork openings shows
  // its rows behind the front, a fence or a row of rack legs shows none.
  // Applies where the model's geometry lets more than two beams reach those
  // blocks: far off and obliquely a pallet's own front row hides them.
  int min_blocks_behind_front = 1;
  // The truck must be able to enter: an object wider than
  // max_approach_obstacle (metres, across the beams) in the corridor the
  // truck sweeps on its final approach makes the pallet blocked
  // (core/planning/approach_corridor.h): from the face out to
  // approach_standoff as wide as the face (only the forks pass there), from
  // there out to approach_depth as wide as the truck, approach_width. The
  // defaults are the docking goal's (standoff 0.3 m plus a straight final
  // approach of 0.8 m, where the truck drives straight at the face and
  // cannot steer round anything) and a 1.5 t counterbalance truck's width;
  // a site sets its truck's (0 depth: no check). Narrower runs of returns
  // are mixed pixels, straps and debris.
  double approach_standoff = 0.3;
  double approach_depth = 1.1;
  double approach_width = 1.05;
  double max_approach_obstacle = 0.08;
  // A pose that shows fewer model points than this is not accepted: too
  // little is seen to tell a pallet from clutter.
  int min_visible_points = 8;
  // Matched points must come from at least this many distinct blocks (or all
  // of a model with fewer): a wall or a box face matches one block's face,
  // a pallet always shows the pattern of several.
  int min_blocks_seen = 2;
  // Of the beams that would hit the model, at least this share must not be
  // hidden behind nearer returns: a pallet mostly behind something is not
  // seen well enough to be accepted.
  double min_unoccluded_ratio = 0.3;
  // Beams along which the model says a block is but the real beam passes
  // through it (farther than match_distance): at most this fraction.
  double max_see_through_ratio = 0.10;
  // With excuse_face_ends, an unmatched simulated point within one beam gap
  // of a face's end, whose beam passes the block, is left out: the edge lies
  // somewhere between two beams. edge_shrink widens that allowance by this
  // share of the face's length (half at each end), for sites whose blocks are
  // chamfered or worn. Off by default: on the real PDT development scans the
  // beam gap alone found 148 of 170 pallets against 141 and 0.3 found 159, but
  // both let more clutter through in simulation (GMA 48x40 among clutter: 4
  // false positives in 150 against 3, over its 2 % bar); docs/accuracy.md.
  bool excuse_face_ends = false;
  double edge_shrink = 0.0;
  // A fit whose weighted residuals exceed the sensor model by this factor
  // (in variance) is held back while the search looks for a cleaner one.
  double max_variance_factor = 6.0;

  bool IsValid(std::string* error) const;
};

// How far a real pallet may depart from its model's drawing (see
// ModelDeviation). Real pallets do not match their drawing to the
// millimetre: on real S3000 scans of EUR pallets the rows behind the front
// face stood 4-9 cm deeper than the EPAL figures and the blocks across the
// face up to 6 % wider apart, which put most of the model outside the 3 cm
// acceptance gate. These are nuisance parameters of the fit, estimated per
// pose within bounds that grow with depth into the pallet, while the front
// face, which the forks need, is held to the model.
struct DeviationOptions {
  bool enabled = true;
  // Bound on a row's offset: this share of its distance from the front row,
  // and at least min_row_bound.
  double max_row_fraction = 0.12;
  double min_row_bound = 0.02;
  // Bound on the width scale across the face.
  double max_width_scale = 0.08;
  // Blocks may be this share smaller than drawn (both width and depth).
  double max_block_shrink = 0.3;
  // Each block behind the front row may stand this far (along x and across)
  // from where its row puts it; 0 turns the per-block offsets off.
  double max_block_offset = 0.02;
  // Grid step of the searches (metres, and for the scale a plain share).
  double step = 0.005;
  // A part seen by fewer points than this keeps the model's figure.
  int min_points = 3;

  bool IsValid(std::string* error) const;
};

// Uncertainty of the accepted poses (GUM, docs/method.md).
struct UncertaintyOptions {
  // Adds a Monte Carlo covariance (GUM Supplement 1) by re-fitting scans
  // perturbed with the sensor noise; the analytic one is always computed.
  bool monte_carlo = false;
  int monte_carlo_samples = 200;

  bool IsValid(std::string* error) const;
};

// How candidates are tested and told apart (core/localize/candidate_evaluation.h).
struct CandidateOptions {
  // Candidates whose match ratio before the fit is below this share of the
  // acceptance threshold are rejected without fitting: the fit moves a
  // right pose by millimetres only.
  double min_ratio_to_fit = 0.6;
  // A fitted candidate this near the match ratio it needs (as a share of
  // it) is worth a second estimate of its deviation and a second fit.
  double near_miss_ratio = 0.85;
  // A near miss is fitted again from its heading turned by this much either
  // way (degrees): the fit's point-to-face association has basins, and a
  // turn of a few degrees moves the rear row's face ends, a metre back, by
  // centimetres onto the faces they belong to.
  double turned_start_deg = 3.0;
  // Step of the block-size nuisance (share of the drawing's size), up to
  // deviation.max_block_shrink.
  double block_shrink_step = 0.1;
  // Trial poses closer than these are one optimum (metres, radians).
  double distinct_position = 0.10;
  double distinct_heading = 0.10;
  // A point this close to a visible face of an accepted pallet is its
  // point (metres): about the scanner's range noise after averaging.
  double explained_distance = 0.015;
  // Most pallets reported by one detection.
  int max_pallets = 8;

  bool IsValid(std::string* error) const;
};

struct LocalizerOptions {
  // One scan's range standard uncertainty (metres); the scanner's datasheet
  // figure. Drives the energy's sigma, the fit weights and the covariance.
  // Config key localizer.range_sigma, and a Localize call's range_sigma.
  double range_sigma = 0.01;
  static constexpr OptionRange kRangeSigmaRange = OptionRange::Above(0, "m");
  // Energy of eq. (1): E = -sum exp(-d / sigma) / (k sigma). sigma = 0 means
  // derive it from range_sigma.
  double energy_sigma = 0.0;
  double energy_k = 1.0;
  // The genetic search starts on a wider energy (this factor times sigma)
  // so that its basin can be found from a coarse population; Nelder-Mead and
  // the fit then work on the sensor's own sigma.
  double coarse_sigma_factor = 6.0;
  // Detection mode (no prior): search the scan out to this range (config
  // key localizer.max_detection_range).
  double max_detection_range = 5.0;
  static constexpr OptionRange kMaxDetectionRangeRange = OptionRange::Above(0, "m");
  // Search rounds (each a fresh genetic search) before giving up (config key
  // localizer.max_attempts; each round costs a search, so a config cannot
  // ask for a million).
  int max_attempts = 2;
  static constexpr OptionRange kMaxAttemptsRange = OptionRange::In(1, 1000);
  // In detection, the rounds of each entry face after the first (at most
  // max_attempts): on both halves of the real development split a later
  // face's second round changed no answer and took a seventh of the time.
  int later_face_attempts = 1;
  // Distinct optima kept from each search and tested for acceptance.
  int max_candidates = 4;
  // Poses proposed per search round by the model's front-row pattern in the
  // scan (see FrontRowHypotheses), tested beside the search's optima.
  int max_hypotheses = 8;
  std::uint64_t seed = 1;

  ScanAveragingOptions averaging;
  GeneticSearchOptions genetic;
  NelderMeadOptions nelder_mead;
  RefinementOptions refinement;
  DeviationOptions deviation;
  AcceptanceOptions acceptance;
  UncertaintyOptions uncertainty;
  CandidateOptions candidates;

  // The sigma of eq. (1) actually used.
  double EffectiveEnergySigma() const { return energy_sigma > 0.0 ? energy_sigma : range_sigma; }

  bool IsValid(std::string* error) const;
};

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_LOCALIZE_LOCALIZER_OPTIONS_H_
