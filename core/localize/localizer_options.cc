#include "core/localize/localizer_options.h"

#include <cmath>

#include "core/common/option_checks.h"
#include "core/common/option_range.h"

namespace palletdock {

// Each range is written once, in the check that also words its message
// ("acceptance.min_match_ratio: must be in (0, 1], not 1.5"). A range a
// server config key exposes is a named constant beside its option instead
// (kMaxAttemptsRange), since palletdockd's settings table uses it too.
namespace {
using R = OptionRange;
}  // namespace

bool GeneticSearchOptions::IsValid(std::string* error) const {
  return CheckOptionRange("genetic.population_size", population_size, R::AtLeast(4), error) &&
         CheckOptionRange("genetic.max_generations", max_generations, R::AtLeast(1), error) &&
         CheckOptionRange("genetic.matings_per_generation", matings_per_generation, R::AtLeast(1),
                          error) &&
         CheckOptionRange("genetic.pnx_eta", pnx_eta, R::Above(0), error) &&
         CheckOptionRange("genetic.stall_generations", stall_generations, R::AtLeast(1), error) &&
         CheckOptionRange("genetic.stall_tolerance", stall_tolerance, R::AtLeast(0), error) &&
         CheckOptionRange("genetic.prior_spread", prior_spread, R::Above(0), error) &&
         CheckOptionRange("genetic.replacement_window", replacement_window, R::AtLeast(0), error) &&
         CheckOptionRange("genetic.local_searches_per_generation", local_searches_per_generation,
                          R::AtLeast(0), error);
}

bool NelderMeadOptions::IsValid(std::string* error) const {
  return CheckOptionRange("nelder_mead.max_iterations", max_iterations, R::AtLeast(1), error) &&
         CheckOptionRange("nelder_mead.initial_step_xy", initial_step_xy, R::Above(0, "m"),
                          error) &&
         CheckOptionRange("nelder_mead.initial_step_theta", initial_step_theta, R::Above(0, "rad"),
                          error) &&
         CheckOptionRange("nelder_mead.energy_tolerance", energy_tolerance, R::AtLeast(0), error);
}

bool RefinementOptions::IsValid(std::string* error) const {
  return CheckOptionRange("refinement.association_distance", association_distance, R::Above(0, "m"),
                          error) &&
         CheckOptionRange("refinement.huber_scale", huber_scale, R::Above(0), error) &&
         CheckOptionRange("refinement.max_iterations", max_iterations, R::AtLeast(1), error) &&
         CheckOptionRange("refinement.block_position_sigma", block_position_sigma,
                          R::FromBelow(0, 0.1, "m"), error) &&
         CheckOptionRange("refinement.face_end_sigma", face_end_sigma, R::FromBelow(0, 0.1, "m"),
                          error);
}

bool DeviationOptions::IsValid(std::string* error) const {
  return CheckOptionRange("deviation.max_row_fraction", max_row_fraction, R::FromBelow(0, 0.5),
                          error) &&
         CheckOptionRange("deviation.min_row_bound", min_row_bound, R::In(0, 0.2, "m"), error) &&
         CheckOptionRange("deviation.max_width_scale", max_width_scale, R::In(0, 0.3), error) &&
         CheckOptionRange("deviation.max_block_shrink", max_block_shrink, R::In(0, 0.5), error) &&
         CheckOptionRange("deviation.max_block_offset", max_block_offset, R::In(0, 0.1, "m"),
                          error) &&
         CheckOptionRange("deviation.step", step, R::AboveUpTo(0, 0.05), error) &&
         CheckOptionRange("deviation.min_points", min_points, R::AtLeast(1), error);
}

bool AcceptanceOptions::IsValid(std::string* error) const {
  if (!CheckOptionRange("acceptance.match_distance", match_distance, R::Above(0, "m"), error) ||
      !CheckOptionRange("acceptance.min_match_ratio", min_match_ratio, R::AboveUpTo(0, 1), error) ||
      !CheckOptionRange("acceptance.match_distance_per_depth", match_distance_per_depth,
                        R::In(0, 0.5), error) ||
      !CheckOptionRange("acceptance.approach_depth", approach_depth, R::In(0, 5, "m"), error) ||
      !CheckOptionRange("acceptance.approach_width", approach_width, R::AboveUpTo(0, 5, "m"),
                        error))
    return false;
  if (!(approach_standoff >= 0.0 && approach_standoff <= approach_depth))
    return OptionError(error, "acceptance.approach_standoff: must be in [0, approach_depth] m");
  return CheckOptionRange("acceptance.max_approach_obstacle", max_approach_obstacle,
                          R::AboveUpTo(0, 1, "m"), error) &&
         CheckOptionRange("acceptance.min_blocks_behind_front", min_blocks_behind_front,
                          R::AtLeast(0), error) &&
         CheckOptionRange("acceptance.max_front_incidence_deg", max_front_incidence_deg,
                          R::AboveUpTo(0, 90, "deg"), error) &&
         CheckOptionRange("acceptance.min_visible_points", min_visible_points, R::AtLeast(1),
                          error) &&
         CheckOptionRange("acceptance.min_blocks_seen", min_blocks_seen, R::AtLeast(1), error) &&
         CheckOptionRange("acceptance.min_unoccluded_ratio", min_unoccluded_ratio, R::In(0, 1),
                          error) &&
         CheckOptionRange("acceptance.max_variance_factor", max_variance_factor, R::AtLeast(1),
                          error) &&
         CheckOptionRange("acceptance.max_see_through_ratio", max_see_through_ratio, R::In(0, 1),
                          error) &&
         CheckOptionRange("acceptance.edge_shrink", edge_shrink, R::In(0, 0.5), error);
}

bool UncertaintyOptions::IsValid(std::string* error) const {
  if (monte_carlo && monte_carlo_samples < 10)
    return OptionError(error, "uncertainty.monte_carlo_samples: must be at least 10");
  return true;
}

bool CandidateOptions::IsValid(std::string* error) const {
  return CheckOptionRange("candidates.min_ratio_to_fit", min_ratio_to_fit, R::AboveUpTo(0, 1),
                          error) &&
         CheckOptionRange("candidates.near_miss_ratio", near_miss_ratio, R::AboveUpTo(0, 1),
                          error) &&
         CheckOptionRange("candidates.turned_start_deg", turned_start_deg, R::In(0, 45, "deg"),
                          error) &&
         CheckOptionRange("candidates.block_shrink_step", block_shrink_step, R::AboveUpTo(0, 1),
                          error) &&
         CheckOptionRange("candidates.distinct_position", distinct_position,
                          R::AboveUpTo(0, 1, "m"), error) &&
         CheckOptionRange("candidates.distinct_heading", distinct_heading,
                          R::AboveUpTo(0, 1, "rad"), error) &&
         CheckOptionRange("candidates.explained_distance", explained_distance,
                          R::AboveUpTo(0, 0.2, "m"), error) &&
         CheckOptionRange("candidates.max_pallets", max_pallets, R::In(1, 1000), error);
}

bool LocalizerOptions::IsValid(std::string* error) const {
  if (!CheckOptionRange("range_sigma", range_sigma, kRangeSigmaRange, error)) return false;
  if (!(energy_sigma >= 0.0 && std::isfinite(energy_sigma)))
    return OptionError(error, "energy_sigma: must be >= 0 (0 derives it from range_sigma)");
  if (!CheckOptionRange("energy_k", energy_k, R::Above(0), error) ||
      !CheckOptionRange("coarse_sigma_factor", coarse_sigma_factor, R::AtLeast(1), error) ||
      !CheckOptionRange("max_detection_range", max_detection_range, kMaxDetectionRangeRange,
                        error) ||
      !CheckOptionRange("max_attempts", max_attempts, kMaxAttemptsRange, error) ||
      !CheckOptionRange("later_face_attempts", later_face_attempts, R::AtLeast(1), error) ||
      !CheckOptionRange("max_candidates", max_candidates, R::AtLeast(1), error) ||
      !CheckOptionRange("max_hypotheses", max_hypotheses, R::AtLeast(0), error))
    return false;
  return averaging.IsValid(error) && genetic.IsValid(error) && nelder_mead.IsValid(error) &&
         refinement.IsValid(error) && deviation.IsValid(error) && acceptance.IsValid(error) &&
         uncertainty.IsValid(error) && candidates.IsValid(error);
}

}  // namespace palletdock
