find_package(GTest REQUIRED)
include(GoogleTest)

# palletdock_add_test(NAME SOURCES... [LIBS lib...]): one GoogleTest binary,
# each TEST registered with ctest.
function(palletdock_add_test name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  # Tests may include anything (fixtures under tests/, the simulator).
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} palletdock_sim palletdock_core
                        GTest::gtest GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
endfunction()

# The unit tests: core and the conversion library in process.
foreach(dir geometry model scan localize sim planning vision docking convert cli)
  add_subdirectory(${dir})
endforeach()
if(PALLETDOCK_SANITIZE)
  return()
endif()
# palletctl, palletdockd and the deployment, as their users run them.
foreach(dir client server deploy soak fuzz)
  add_subdirectory(${dir})
endforeach()

if(PALLETDOCK_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
