target_sources(palletdock_sim PRIVATE
  scene.cc
  scanner.cc
  lidar_simulator.cc
  scene_generator.cc
  scene_appearance.cc
  camera_renderer.cc
  calibration_board.cc
  vehicle_model.cc
  differential_drive_model.cc
  tricycle_forklift_model.cc
  docking_simulation.cc
)
