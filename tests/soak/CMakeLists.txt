# palletdock_soak: a longer soak and fault run for a person (not a ctest
# test); tests/soak/run-soak.sh runs it.
add_executable(palletdock_soak soak_main.cc)
target_link_libraries(palletdock_soak PRIVATE
  palletdock_server_process palletdock_client palletdock_proto palletdock_sim palletdock_core)
target_compile_definitions(palletdock_soak PRIVATE PALLETDOCKD_PATH="$<TARGET_FILE:palletdockd>")
add_dependencies(palletdock_soak palletdockd)

# A short run of the probes phase (issue 26's probes, 3 rounds, ~10 s): the
# server lives, every probe gets its answer, health <= 100 ms, RSS bounded.
# Longer: tests/soak/run-soak.sh build --phases probes --probe-rounds 200
add_test(NAME soak.probes_short
  COMMAND palletdock_soak --phases probes --probe-rounds 3 --rss-limit-mb 512)
set_tests_properties(soak.probes_short PROPERTIES LABELS "soak" TIMEOUT 300)
