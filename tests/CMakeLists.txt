find_package(GTest REQUIRED)
include(GoogleTest)

# palletdock_add_test(NAME SOURCES... [LIBS lib...] [LABELS label...]): one
# GoogleTest binary, each TEST registered with ctest under LABELS (ctest -L).
# In the unit-test directories below every test is labelled "unit" (in
# process); a binary named *_accuracy_test or *_robustness_test, or given
# LABELS accuracy, also "accuracy": it measures rates over many simulated
# scenes, minutes under the sanitizers, so the asan tree does not build it
# (the release tree runs it).
function(palletdock_add_test name)
  cmake_parse_arguments(ARG "" "" "LIBS;LABELS" ${ARGN})
  set(labels ${palletdock_test_labels} ${ARG_LABELS})
  if("unit" IN_LIST labels AND name MATCHES "_(accuracy|robustness)_test$")
    list(APPEND labels accuracy)
  endif()
  if(PALLETDOCK_SANITIZE AND "accuracy" IN_LIST labels)
    return()
  endif()
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  # Tests may include anything (fixtures under tests/, the simulator).
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} palletdock_sim palletdock_core
                        GTest::gtest GTest::gtest_main)
  set(properties TIMEOUT 900)
  if(labels)
    list(JOIN labels "\\;" joined)  # one LABELS value through gtest_discover_tests' script
    list(APPEND properties LABELS "${joined}")
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${properties})
  if("unit" IN_LIST labels)
    add_dependencies(palletdock_unit_tests ${name})
  endif()
endfunction()

# Every binary of the unit tests (the asan preset builds only this).
add_custom_target(palletdock_unit_tests)
# The unit tests: core and the conversion library in process.
set(palletdock_test_labels unit)
foreach(dir geometry model scan localize sim planning vision docking convert cli)
  add_subdirectory(${dir})
endforeach()
set(palletdock_test_labels)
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
