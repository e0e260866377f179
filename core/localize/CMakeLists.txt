target_sources(palletdock_core PRIVATE
  acceptance_check.cc
  candidate_evaluation.cc
  distance_field_cache.cc
  energy_function.cc
  front_row_hypotheses.cc
  genetic_search.cc
  localizer.cc
  localizer_options.cc
  model_distance_field.cc
  nelder_mead.cc
  pose_refinement.cc
  deviation_estimator.cc
  localize_request.cc
  localize_verdict.cc
  search_region.cc
  site_model_fit.cc
)
