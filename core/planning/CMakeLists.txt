target_sources(palletdock_core PRIVATE
  curvature_segment.cc
  path.cc
  segment_newton.cc
  initial_guess_table.cc
  path_solver.cc
  vehicle_limits.cc
  velocity_profile.cc
  docking_goal.cc
  approach_corridor.cc
  path_projector.cc
  pc_sliding_controller.cc
  docking_state.cc
)
