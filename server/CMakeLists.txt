# palletdockd: the gRPC service over the conversion library (proto/convert) and core. Everything but
# main() is a library so the tests can run the pieces in-process too.
add_library(palletdock_server STATIC
  allocator_tuning.cc
  dock_handler.cc
  fair_queue.cc
  grpc_status.cc
  health_service.cc
  http_endpoint.cc
  localization_metrics.cc
  localize_handler.cc
  log.cc
  malformed_request.cc
  metrics_page.cc
  palletdock_server.cc
  palletdock_service.cc
  plan_path_handler.cc
  process_metrics.cc
  prometheus_metrics.cc
  rate_limiter.cc
  request_checks.cc
  server_options.cc
  session_registry.cc
  tls_credentials.cc
  tls_identity.cc
  work_pool.cc
)
palletdock_include_root(palletdock_server server)
target_compile_definitions(palletdock_server PRIVATE PROJECT_VERSION="${PROJECT_VERSION}")
target_link_libraries(palletdock_server PUBLIC
  palletdock_core palletdock_cli palletdock_proto palletdock_grpc
  gRPC::grpc++ gRPC::grpc++_reflection prometheus-cpp::core civetweb::civetweb Threads::Threads)

add_executable(palletdockd main.cc)
target_link_libraries(palletdockd PRIVATE palletdock_server)
target_compile_definitions(palletdockd PRIVATE PALLETDOCK_VERSION="${PROJECT_VERSION}")
