find_package(benchmark REQUIRED)

# Benchmarks are built with the tests but never run by ctest: speed is
# measured by running them by hand (see docs/accuracy.md), not asserted.
function(palletdock_add_benchmark name)
  add_executable(${name} ${ARGN})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE palletdock_sim palletdock_core benchmark::benchmark
                        benchmark::benchmark_main)
endfunction()

palletdock_add_benchmark(localizer_benchmark localizer_benchmark.cc)
palletdock_add_benchmark(planning_benchmark planning_benchmark.cc)
palletdock_add_benchmark(vision_benchmark vision_benchmark.cc)
# Reads request files for the real-scan benchmark.
target_link_libraries(localizer_benchmark PRIVATE palletdock_proto)

# What the fleet page costs the server (docs/operations.md "Fleet page").
palletdock_add_benchmark(fleet_page_benchmark fleet_page_benchmark.cc)
target_link_libraries(fleet_page_benchmark PRIVATE palletdock_server)
