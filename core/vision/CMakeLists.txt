target_sources(palletdock_core PRIVATE
  camera_calibration.cc
  chessboard.cc
  colour_model.cc
  colour_point_filter.cc
  vision_localization.cc
  colour_calibration.cc
  extrinsic_calibration.cc
  intrinsic_calibration.cc
)
