#include "core/localize/localizer_options.h"

#include <cmath>

#include "core/common/option_checks.h"
#include "core/common/option_range.h"

namespace palletdock {

bool GeneticSearchOptions::IsValid(std::string* error) const {
  if (population_size < 4) return OptionError(error, "genetic.population_size: must be at least 4");
  if (max_generations < 1) return OptionError(error, "genetic.max_generations: must be at least 1");
  if (matings_per_generation < 1)
    return OptionError(error, "genetic.matings_per_generation: must be at least 1");
  if (!IsPositiveFinite(pnx_eta)) return OptionError(error, "genetic.pnx_eta: must be positive");
  if (stall_generations < 1)
    return OptionError(error, "genetic.stall_generations: must be at least 1");
  if (!(stall_tolerance >= 0.0)) return OptionError(error, "genetic.stall_tolerance: must be >= 0");
  if (!IsPositiveFinite(prior_spread))
    return OptionError(error, "genetic.prior_spread: must be positive");
  if (replacement_window < 0) return OptionError(error, "genetic.replacement_window: must be >= 0");
  if (local_searches_per_generation < 0)
    return OptionError(error, "genetic.local_searches_per_generation: must be >= 0");
  return true;
}

bool NelderMeadOptions::IsValid(std::string* error) const {
  if (max_iterations < 1)
    return OptionError(error, "nelder_mead.max_iterations: must be at least 1");
  if (!IsPositiveFinite(initial_step_xy))
    return OptionError(error, "nelder_mead.initial_step_xy: must be positive");
  if (!IsPositiveFinite(initial_step_theta))
    return OptionError(error, "nelder_mead.initial_step_theta: must be positive");
  if (!(energy_tolerance >= 0.0))
    return OptionError(error, "nelder_mead.energy_tolerance: must be >= 0");
  return true;
}

bool RefinementOptions::IsValid(std::string* error) const {
  if (!IsPositiveFinite(association_distance))
    return OptionError(error, "refinement.association_distance: must be positive");
  if (!IsPositiveFinite(huber_scale))
    return OptionError(error, "refinement.huber_scale: must be positive");
  if (max_iterations < 1)
    return OptionError(error, "refinement.max_iterations: must be at least 1");
  if (!(block_position_sigma >= 0.0 && block_position_sigma < 0.1))
    return OptionError(error, "refinement.block_position_sigma: must be in [0, 0.1) m");
  if (!(face_end_sigma >= 0.0 && face_end_sigma < 0.1))
    return OptionError(error, "refinement.face_end_sigma: must be in [0, 0.1) m");
  return true;
}

bool DeviationOptions::IsValid(std::string* error) const {
  if (!(max_row_fraction >= 0.0 && max_row_fraction < 0.5))
    return OptionError(error, "deviation.max_row_fraction: must be in [0, 0.5)");
  if (!(min_row_bound >= 0.0 && min_row_bound <= 0.2))
    return OptionError(error, "deviation.min_row_bound: must be in [0, 0.2] m");
  if (!(max_width_scale >= 0.0 && max_width_scale <= 0.3))
    return OptionError(error, "deviation.max_width_scale: must be in [0, 0.3]");
  if (!(max_block_shrink >= 0.0 && max_block_shrink <= 0.5))
    return OptionError(error, "deviation.max_block_shrink: must be in [0, 0.5]");
  if (!(max_block_offset >= 0.0 && max_block_offset <= 0.1))
    return OptionError(error, "deviation.max_block_offset: must be in [0, 0.1] m");
  if (!(step > 0.0 && step <= 0.05))
    return OptionError(error, "deviation.step: must be in (0, 0.05]");
  if (min_points < 1) return OptionError(error, "deviation.min_points: must be at least 1");
  return true;
}

bool AcceptanceOptions::IsValid(std::string* error) const {
  if (!IsPositiveFinite(match_distance))
    return OptionError(error, "acceptance.match_distance: must be positive");
  if (!(min_match_ratio > 0.0 && min_match_ratio <= 1.0))
    return OptionError(error, "acceptance.min_match_ratio: must be in (0, 1]");
  if (!(match_distance_per_depth >= 0.0 && match_distance_per_depth <= 0.5))
    return OptionError(error, "acceptance.match_distance_per_depth: must be in [0, 0.5]");
  if (!(approach_depth >= 0.0 && approach_depth <= 5.0))
    return OptionError(error, "acceptance.approach_depth: must be in [0, 5] m");
  if (!(approach_width > 0.0 && approach_width <= 5.0))
    return OptionError(error, "acceptance.approach_width: must be in (0, 5] m");
  if (!(approach_standoff >= 0.0 && approach_standoff <= approach_depth))
    return OptionError(error, "acceptance.approach_standoff: must be in [0, approach_depth] m");
  if (!(max_approach_obstacle > 0.0 && max_approach_obstacle <= 1.0))
    return OptionError(error, "acceptance.max_approach_obstacle: must be in (0, 1] m");
  if (min_blocks_behind_front < 0)
    return OptionError(error, "acceptance.min_blocks_behind_front: must be >= 0");
  if (!(max_front_incidence_deg > 0.0 && max_front_incidence_deg <= 90.0))
    return OptionError(error, "acceptance.max_front_incidence_deg: must be in (0, 90]");
  if (min_visible_points < 1)
    return OptionError(error, "acceptance.min_visible_points: must be at least 1");
  if (min_blocks_seen < 1)
    return OptionError(error, "acceptance.min_blocks_seen: must be at least 1");
  if (!(min_unoccluded_ratio >= 0.0 && min_unoccluded_ratio <= 1.0))
    return OptionError(error, "acceptance.min_unoccluded_ratio: must be in [0, 1]");
  if (!(max_variance_factor >= 1.0 && std::isfinite(max_variance_factor)))
    return OptionError(error, "acceptance.max_variance_factor: must be >= 1");
  if (!(max_see_through_ratio >= 0.0 && max_see_through_ratio <= 1.0))
    return OptionError(error, "acceptance.max_see_through_ratio: must be in [0, 1]");
  if (!(edge_shrink >= 0.0 && edge_shrink <= 0.5))
    return OptionError(error, "acceptance.edge_shrink: must be in [0, 0.5]");
  return true;
}

bool UncertaintyOptions::IsValid(std::string* error) const {
  if (monte_carlo && monte_carlo_samples < 10)
    return OptionError(error, "uncertainty.monte_carlo_samples: must be at least 10");
  return true;
}

bool CandidateOptions::IsValid(std::string* error) const {
  if (!(min_ratio_to_fit > 0.0 && min_ratio_to_fit <= 1.0))
    return OptionError(error, "candidates.min_ratio_to_fit: must be in (0, 1]");
  if (!(near_miss_ratio > 0.0 && near_miss_ratio <= 1.0))
    return OptionError(error, "candidates.near_miss_ratio: must be in (0, 1]");
  if (!(turned_start_deg >= 0.0 && turned_start_deg <= 45.0))
    return OptionError(error, "candidates.turned_start_deg: must be in [0, 45] deg");
  if (!(block_shrink_step > 0.0 && block_shrink_step <= 1.0))
    return OptionError(error, "candidates.block_shrink_step: must be in (0, 1]");
  if (!(distinct_position > 0.0 && distinct_position <= 1.0))
    return OptionError(error, "candidates.distinct_position: must be in (0, 1] m");
  if (!(distinct_heading > 0.0 && distinct_heading <= 1.0))
    return OptionError(error, "candidates.distinct_heading: must be in (0, 1] rad");
  if (!(explained_distance > 0.0 && explained_distance <= 0.2))
    return OptionError(error, "candidates.explained_distance: must be in (0, 0.2] m");
  if (max_pallets < 1 || max_pallets > 1000)
    return OptionError(error, "candidates.max_pallets: must be in [1, 1000]");
  return true;
}

bool LocalizerOptions::IsValid(std::string* error) const {
  if (!CheckOptionRange("range_sigma", range_sigma, kRangeSigmaRange, error)) return false;
  if (!(energy_sigma >= 0.0 && std::isfinite(energy_sigma)))
    return OptionError(error, "energy_sigma: must be >= 0 (0 derives it from range_sigma)");
  if (!IsPositiveFinite(energy_k)) return OptionError(error, "energy_k: must be positive");
  if (!(coarse_sigma_factor >= 1.0 && std::isfinite(coarse_sigma_factor)))
    return OptionError(error, "coarse_sigma_factor: must be >= 1");
  if (!CheckOptionRange("max_detection_range", max_detection_range, kMaxDetectionRangeRange, error))
    return false;
  if (!CheckOptionRange("max_attempts", max_attempts, kMaxAttemptsRange, error)) return false;
  if (later_face_attempts < 1) return OptionError(error, "later_face_attempts: must be at least 1");
  if (max_candidates < 1) return OptionError(error, "max_candidates: must be at least 1");
  if (max_hypotheses < 0) return OptionError(error, "max_hypotheses: must be >= 0");
  return averaging.IsValid(error) && genetic.IsValid(error) && nelder_mead.IsValid(error) &&
         refinement.IsValid(error) && deviation.IsValid(error) && acceptance.IsValid(error) &&
         uncertainty.IsValid(error) && candidates.IsValid(error);
}

}  // namespace palletdock
