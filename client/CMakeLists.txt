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

# The installed C++ client: `find_package(palletdock CONFIG)` then
# `target_link_libraries(app palletdock::client)` (client/examples,
# docs/api.md). Self-contained: the client library, the generated messages
# and stubs it is built on (never core or the conversion library), the
# headers of everything its headers include, and a package configuration that
# finds protobuf and gRPC. Headers go under include/palletdock/ and keep the
# form the build uses ("client/lib/palletdock_client.h",
# "palletdock/v1/localize.pb.h"), so that nothing is put into include/ itself.
include(CMakePackageConfigHelpers)
set(palletdock_cmake_dir lib/cmake/palletdock)
set_target_properties(palletdock_client PROPERTIES EXPORT_NAME client)
set_target_properties(palletdock_grpc PROPERTIES EXPORT_NAME grpc)
set_target_properties(palletdock_messages PROPERTIES EXPORT_NAME messages)
target_include_directories(palletdock_messages INTERFACE $<INSTALL_INTERFACE:include/palletdock>)
install(TARGETS palletdock_client palletdock_grpc palletdock_messages EXPORT palletdockTargets
        ARCHIVE DESTINATION lib)
install(FILES lib/palletdock_client.h lib/resumable_dock_stream.h lib/metrics_scrape.h
        DESTINATION include/palletdock/client/lib)
install(DIRECTORY ${PROJECT_BINARY_DIR}/proto/palletdock ${PROJECT_BINARY_DIR}/proto/grpc
        DESTINATION include/palletdock FILES_MATCHING PATTERN "*.pb.h")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/proto/palletdock DESTINATION share/palletdock/proto
        FILES_MATCHING PATTERN "*.proto")
install(EXPORT palletdockTargets NAMESPACE palletdock:: DESTINATION ${palletdock_cmake_dir})
configure_package_config_file(palletdockConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/palletdockConfig.cmake INSTALL_DESTINATION ${palletdock_cmake_dir})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/palletdockConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/palletdockConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/palletdockConfigVersion.cmake
        DESTINATION ${palletdock_cmake_dir})
add_subdirectory(vda5050)
