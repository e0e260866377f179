# palletdockd started as a user starts it, on a free loopback port, and
# stopped again: the tests here and the soak (tests/soak) share it. With
# LongCall, the seconds-long Localize the fault tests keep in flight.
add_library(palletdock_server_process STATIC server_process.cc long_call.cc)
target_include_directories(palletdock_server_process PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(palletdock_server_process PUBLIC palletdock_client palletdock_proto)
target_compile_definitions(palletdock_server_process PRIVATE
  PALLETDOCKD_PATH="$<TARGET_FILE:palletdockd>")

# palletdockd on loopback: the built server binary started as a user starts it.
palletdock_add_test(server_integration_test
  server_integration_test.cc
  LIBS palletdock_server_process palletdock_simulated_truck palletdock_client palletdock_proto)
target_compile_definitions(server_integration_test PRIVATE
  PALLETDOCKD_PATH="$<TARGET_FILE:palletdockd>"
  PALLETCTL_PATH="$<TARGET_FILE:palletctl>")
add_dependencies(server_integration_test palletdockd palletctl)

# Faults: cancelled work, killed servers, broken networks, slow clients, overload.
palletdock_add_test(fault_integration_test
  fault_integration_test.cc
  LIBS palletdock_server_process palletdock_client palletdock_proto)
target_compile_definitions(fault_integration_test PRIVATE
  PALLETDOCKD_PATH="$<TARGET_FILE:palletdockd>")
add_dependencies(fault_integration_test palletdockd)
palletdock_add_test(fault_resume_integration_test
  fault_resume_integration_test.cc
  LIBS palletdock_server_process palletdock_simulated_truck palletdock_client palletdock_proto)
target_compile_definitions(fault_resume_integration_test PRIVATE
  PALLETDOCKD_PATH="$<TARGET_FILE:palletdockd>")
add_dependencies(fault_resume_integration_test palletdockd)

# The work pool's wake-ups, bound and drain on a portless gRPC server.
palletdock_add_test(work_pool_test work_pool_test.cc LIBS palletdock_server)

# The fleet page's per-session trace: bounded lists, its drawing, the registry's list.
palletdock_add_test(session_trace_test session_trace_test.cc LIBS palletdock_server)

# A Dock start's limits, and the words a no-path abort uses for them.
palletdock_add_test(dock_start_checks_test dock_start_checks_test.cc LIBS palletdock_server)

# grpc.health.v1 Check and Watch over an in-process channel.
palletdock_add_test(health_service_test health_service_test.cc LIBS palletdock_server)

# Per-truck token buckets on an injected clock.
palletdock_add_test(rate_limiter_test rate_limiter_test.cc LIBS palletdock_server)

# TLS, mutual TLS with truck certificates (made with the openssl command at
# test time), plaintext off loopback, per-truck rate limits: palletdockd
# started as a user starts it.
palletdock_add_test(tls_integration_test
  tls_integration_test.cc
  LIBS palletdock_server_process palletdock_client palletdock_proto)
target_compile_definitions(tls_integration_test PRIVATE
  PALLETDOCKD_PATH="$<TARGET_FILE:palletdockd>"
  PALLETCTL_PATH="$<TARGET_FILE:palletctl>"
  HEALTH_PROBE_PATH="$<TARGET_FILE:palletdock_health_probe>")
add_dependencies(tls_integration_test palletdockd palletctl palletdock_health_probe)

# Server reflection, through a client of the reflection protocol.
add_library(reflection_client_proto STATIC proto/reflection_client.proto)
protobuf_generate(TARGET reflection_client_proto LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
protobuf_generate(TARGET reflection_client_proto LANGUAGE grpc
  GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
  PLUGIN "protoc-gen-grpc=\$<TARGET_FILE:gRPC::grpc_cpp_plugin>"
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(reflection_client_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(reflection_client_proto PUBLIC gRPC::grpc++ protobuf::libprotobuf)
palletdock_add_test(reflection_integration_test
  reflection_integration_test.cc
  LIBS palletdock_server_process reflection_client_proto palletdock_client)
target_compile_definitions(reflection_integration_test PRIVATE
  PALLETDOCKD_PATH="$<TARGET_FILE:palletdockd>")
add_dependencies(reflection_integration_test palletdockd)

# Dock streams with camera images and the vision filter.
palletdock_add_test(dock_vision_integration_test
  dock_vision_integration_test.cc
  LIBS palletdock_server_process palletdock_simulated_truck palletdock_client palletdock_proto)
target_compile_definitions(dock_vision_integration_test PRIVATE
  PALLETDOCKD_PATH="$<TARGET_FILE:palletdockd>")
add_dependencies(dock_vision_integration_test palletdockd)

# Issue 15's faults: the metrics listener, shutdown with work in flight,
# client-model and image limits, ports and addresses, echoed names,
# malformed protobuf, Dock start validation and parked sessions.
palletdock_add_test(hardening_integration_test
  hardening_integration_test.cc
  LIBS palletdock_server_process palletdock_client palletdock_proto)
target_compile_definitions(hardening_integration_test PRIVATE
  PALLETDOCKD_PATH="$<TARGET_FILE:palletdockd>")
add_dependencies(hardening_integration_test palletdockd)
palletdock_add_test(hardening_unit_test hardening_unit_test.cc LIBS palletdock_server)
# palletdockd's flag and config-key table (server_options.cc) against
# ServerConfig and docs/operations.md.
palletdock_add_test(server_options_test server_options_test.cc LIBS palletdock_server)
target_compile_definitions(server_options_test PRIVATE PALLETDOCK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Docking accuracy of simulated trucks over live streams, with emulated
# network latency, jitter and loss.
palletdock_add_test(dock_accuracy_integration_test
  dock_accuracy_integration_test.cc
  LIBS palletdock_server_process palletdock_simulated_truck palletdock_client palletdock_proto)
target_compile_definitions(dock_accuracy_integration_test PRIVATE
  PALLETDOCKD_PATH="$<TARGET_FILE:palletdockd>")
add_dependencies(dock_accuracy_integration_test palletdockd)
# Issue 26: three replicas behind a real haproxy (deploy/haproxy/haproxy.cfg),
# simulated trucks docking in real time, one replica killed mid-docking. The
# 30 real-time trucks and three servers need the 2 cores to themselves: beside
# two processes that kept both cores busy, one truck in 30 docked 0.32-0.39 deg
# off (bar 0.3) in 5 of 12 runs, of this code and of the code before it alike;
# alone, 5 of 5 runs passed (worst 0.20 deg), beside one busy core 4 of 4
# (worst 0.25 deg).
palletdock_add_test(replica_failover_integration_test
  replica_failover_integration_test.cc
  PROCESSORS 2
  LIBS palletdock_server_process palletdock_simulated_truck palletdock_client palletdock_proto)
target_compile_definitions(replica_failover_integration_test PRIVATE
  PALLETDOCKD_PATH="$<TARGET_FILE:palletdockd>"
  HEALTH_PROBE_DIR="$<TARGET_FILE_DIR:palletdock_health_probe>"
  PALLETDOCK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(replica_failover_integration_test palletdockd palletdock_health_probe)

# Issue 26's fault table (rows 1-12) and issue 29's start and stop rows,
# each against the built palletdockd (PALLETDOCKD_UNDER_TEST=PATH: another).
palletdock_add_test(fault_table_integration_test
  fault_table_integration_test.cc
  LIBS palletdock_server_process palletdock_client palletdock_proto)
target_compile_definitions(fault_table_integration_test PRIVATE
  PALLETDOCKD_PATH="$<TARGET_FILE:palletdockd>")
add_dependencies(fault_table_integration_test palletdockd palletctl)

# Issue 26, row 1, in headless Chromium: a page's new WebSocket(...) to the
# metrics port is refused and the server lives.
find_program(PALLETDOCK_CHROMIUM chromium)
find_program(PALLETDOCK_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(PALLETDOCK_CHROMIUM AND PALLETDOCK_PYTHON3)
  add_test(NAME server.websocket_browser
           COMMAND ${PALLETDOCK_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/websocket_browser_test.py
                   $<TARGET_FILE:palletdockd>)
else()
  add_test(NAME server.websocket_browser
           COMMAND sh -c "echo 'chromium not found: run deploy/install-deps.sh' >&2; exit 1")
endif()
set_tests_properties(server.websocket_browser PROPERTIES TIMEOUT 180)
