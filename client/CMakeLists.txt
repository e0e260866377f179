# The C++ client of palletdockd (AGV onboard code, WMS integrations, palletctl).
add_library(palletdock_client STATIC
  lib/metrics_scrape.cc lib/palletdock_client.cc lib/resumable_dock_stream.cc)
palletdock_include_root(palletdock_client client/lib)
target_link_libraries(palletdock_client PUBLIC palletdock_grpc gRPC::grpc++)

# A simulated truck docking over a live Dock stream (palletctl simulate-dock
# --server, bench --dock), a library so that the server's integration tests
# drive the same truck instead of compiling it again.
add_library(palletdock_simulated_truck STATIC palletctl/simulated_truck.cc)
palletdock_include_root(palletdock_simulated_truck client/palletctl)
target_link_libraries(palletdock_simulated_truck PUBLIC
  palletdock_client palletdock_proto palletdock_sim)

add_executable(palletctl
  palletctl/main.cc
  palletctl/command_line.cc
  palletctl/localize_command.cc
  palletctl/docking_plot.cc
  palletctl/localize_plot.cc
  palletctl/model_command.cc
  palletctl/vision_flags.cc
  palletctl/simulate_scan_command.cc
  palletctl/plan_command.cc
  palletctl/simulate_dock_command.cc
  palletctl/dock_command.cc
  palletctl/bench_command.cc
  palletctl/calibrate_command.cc
  palletctl/calibrate_colour_command.cc
  palletctl/tls_flags.cc
)
target_link_libraries(palletctl PRIVATE
  palletdock_simulated_truck palletdock_proto_sim palletdock_proto palletdock_sim palletdock_core
  palletdock_client palletdock_cli)
target_compile_definitions(palletctl PRIVATE PALLETDOCK_VERSION="${PROJECT_VERSION}")
install(TARGETS palletctl RUNTIME DESTINATION bin)

add_subdirectory(python)
add_subdirectory(vda5050)
