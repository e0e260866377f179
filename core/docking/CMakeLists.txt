target_sources(palletdock_core PRIVATE
  odometry_fusion.cc
)
