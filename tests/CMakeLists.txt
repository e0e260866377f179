find_package(GTest REQUIRED)
include(GoogleTest)

# palletdock_add_test(NAME SOURCES... [LIBS lib...]): one GoogleTest binary,
# each TEST registered with ctest.
function(palletdock_add_test name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE palletdock_core ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
endfunction()

foreach(dir common geometry model scan localize sim planning vision docking adapters client server deploy soak)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
add_subdirectory(cli)
add_subdirectory(fuzz)

if(PALLETDOCK_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
