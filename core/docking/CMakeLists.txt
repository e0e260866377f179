target_sources(palletdock_core PRIVATE
  docking_session.cc
  docking_session_options.cc
  odometry_fusion.cc
)
