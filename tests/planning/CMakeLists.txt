palletdock_add_test(planning_test
  curvature_segment_test.cc
  path_test.cc
  vehicle_limits_test.cc
  path_solver_test.cc
  segment_newton_test.cc
  velocity_profile_test.cc
  docking_goal_test.cc
  approach_corridor_test.cc
  path_projector_test.cc
  pc_sliding_controller_test.cc
  vehicle_models_test.cc
)
# Closed-loop statistics on their own, so ctest runs them beside the rest.
palletdock_add_test(docking_simulation_test docking_simulation_test.cc)
