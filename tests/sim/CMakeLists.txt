palletdock_add_test(scene_test scene_test.cc)
palletdock_add_test(scanner_test scanner_test.cc)
palletdock_add_test(lidar_simulator_test lidar_simulator_test.cc)
palletdock_add_test(scene_generator_test scene_generator_test.cc)
palletdock_add_test(simulate_scan_command_test simulate_scan_command_test.cc
  ${PROJECT_SOURCE_DIR}/client/palletctl/simulate_scan_command.cc
  ${PROJECT_SOURCE_DIR}/client/palletctl/command_line.cc
  LIBS palletdock_adapters palletdock_cli)
