target_sources(palletdock_core PRIVATE pallet_model.cc builtin_models.cc model_deviation.cc
  model_outline.cc fork_openings.cc entry_face.cc)
