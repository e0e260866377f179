find_package(benchmark REQUIRED)

# Benchmarks are built with the tests but never run by ctest: speed is
# measured by running them by hand (see docs/accuracy.md), not asserted.
function(palletdock_add_benchmark name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE palletdock_core benchmark::benchmark benchmark::benchmark_main)
endfunction()

foreach(bench localizer planning vision)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${bench}_benchmark.cc)
    palletdock_add_benchmark(${bench}_benchmark ${bench}_benchmark.cc)
  endif()
endforeach()
# Reads request files for the real-scan benchmark.
if(TARGET localizer_benchmark)
  target_link_libraries(localizer_benchmark PRIVATE palletdock_adapters)
endif()

# What the fleet page costs the server (docs/operations.md "Fleet page").
palletdock_add_benchmark(fleet_page_benchmark fleet_page_benchmark.cc)
target_link_libraries(fleet_page_benchmark PRIVATE palletdock_server)
