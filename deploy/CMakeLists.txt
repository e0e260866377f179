# The container's health probe (see health_probe.cc for why it exists).
add_executable(palletdock_health_probe health_probe.cc)
set_target_properties(palletdock_health_probe PROPERTIES OUTPUT_NAME palletdock-health-probe)
target_link_libraries(palletdock_health_probe PRIVATE palletdock_client palletdock_cli)
install(TARGETS palletdock_health_probe RUNTIME DESTINATION bin)
