# palletdockd: the gRPC service over the conversion library (proto/convert) and core. Everything but
# main() is a library so the tests can run the pieces in-process too.
add_library(palletdock_server STATIC
  allocator_tuning.cc
  call_ledger.cc
  dock_attach.cc
  dock_handler.cc
  dock_kind_names.cc
  dock_localizations.cc
  dock_message_checks.cc
  dock_start_checks.cc
  dock_stream_messages.cc
  event_loop.cc
  fair_queue.cc
  fleet_outcome.cc
  fd_limit_watch.cc
  fleet_page.cc
  fleet_snapshot.cc
  grpc_status.cc
  health_service.cc
  http_endpoint.cc
  listening_socket.cc
  localization_metrics.cc
  localize_handler.cc
  localize_job.cc
  log.cc
  malformed_request.cc
  metrics_page.cc
  palletdock_server.cc
  palletdock_service.cc
  plan_path_handler.cc
  plan_path_job.cc
  process_metrics.cc
  prometheus_metrics.cc
  rate_limiter.cc
  request_limits.cc
  server_options.cc
  server_settings.cc
  session_registry.cc
  session_drop.cc
  session_trace.cc
  start_banner.cc
  stream_rpc.cc
  tls_credentials.cc
  tls_identity.cc
  unary_rpc.cc
  work_pool.cc
)
palletdock_include_root(palletdock_server server)
target_compile_definitions(palletdock_server PRIVATE PROJECT_VERSION="${PROJECT_VERSION}")

# The fleet page's HTML, script and style, built into the binary.
set(fleet_page_files fleet_page/index.html fleet_page/fleet.js fleet_page/fleet.css)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/fleet_page_assets.h
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/fleet_page
          -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/fleet_page_assets.h
          -P ${CMAKE_CURRENT_SOURCE_DIR}/fleet_page/embed.cmake
  DEPENDS ${fleet_page_files} fleet_page/embed.cmake
  COMMENT "Embedding the fleet page")
target_sources(palletdock_server PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/fleet_page_assets.h)
target_include_directories(palletdock_server PRIVATE ${CMAKE_BINARY_DIR})
target_link_libraries(palletdock_server PUBLIC
  palletdock_core palletdock_cli palletdock_proto palletdock_grpc
  gRPC::grpc++ gRPC::grpc++_reflection prometheus-cpp::core PkgConfig::MICROHTTPD Threads::Threads)

add_executable(palletdockd main.cc)
target_link_libraries(palletdockd PRIVATE palletdock_server)
target_compile_definitions(palletdockd PRIVATE PALLETDOCK_VERSION="${PROJECT_VERSION}")
# cmake --install build [--prefix DIR]: DIR/bin/palletdockd (README "Install").
install(TARGETS palletdockd RUNTIME DESTINATION bin)
