# palletdock_soak: a longer soak and fault run for a person (not a ctest
# test); tests/soak/run-soak.sh runs it.
add_executable(palletdock_soak soak_main.cc)
target_link_libraries(palletdock_soak PRIVATE
  palletdock_server_process palletdock_client palletdock_proto palletdock_sim palletdock_core)
target_compile_definitions(palletdock_soak PRIVATE PALLETDOCKD_PATH="$<TARGET_FILE:palletdockd>")
add_dependencies(palletdock_soak palletdockd)
