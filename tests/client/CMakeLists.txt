foreach(name palletctl_localize_test palletctl_plan_test palletctl_vision_test)
  palletdock_add_test(${name} ${name}.cc LIBS palletdock_adapters)
  target_compile_definitions(${name} PRIVATE PALLETCTL_PATH="$<TARGET_FILE:palletctl>")
  add_dependencies(${name} palletctl)
endforeach()

palletdock_add_test(resumable_dock_stream_test resumable_dock_stream_test.cc LIBS palletdock_client)
palletdock_add_test(metrics_scrape_test metrics_scrape_test.cc LIBS palletdock_client)

# The emulated network of the simulated truck (delays, order, loss).
palletdock_add_test(network_emulation_test network_emulation_test.cc)
