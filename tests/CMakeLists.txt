find_package(GTest REQUIRED)
include(GoogleTest)

# palletdock_add_test(NAME SOURCES... [LIBS lib...] [LABEL label]): one
# GoogleTest binary, each TEST registered with ctest under LABEL (ctest -L).
# In the unit-test directories below the label is "unit" (fast, in process),
# or "accuracy" for a binary named *_accuracy_test or *_robustness_test or
# given LABEL accuracy: in process too, but it measures rates over many
# simulated scenes, minutes under the sanitizers, so the asan tree does not
# build it (the release tree runs it).
function(palletdock_add_test name)
  # PROCESSORS N: the cores the test needs to itself (ctest runs nothing
  # beside it beyond -j), for tests whose figures are real-time behaviour.
  cmake_parse_arguments(ARG "" "LABEL;PROCESSORS" "LIBS" ${ARGN})
  set(label ${palletdock_test_label})
  if(ARG_LABEL)
    set(label ${ARG_LABEL})
  elseif(label STREQUAL "unit" AND name MATCHES "_(accuracy|robustness)_test$")
    set(label accuracy)
  endif()
  if(PALLETDOCK_SANITIZE AND label STREQUAL "accuracy")
    return()
  endif()
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  # Tests may include anything (fixtures under tests/, the simulator).
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} palletdock_sim palletdock_core
                        GTest::gtest GTest::gtest_main)
  set(properties TIMEOUT 900)
  if(label)
    list(APPEND properties LABELS ${label})
  endif()
  if(ARG_PROCESSORS)
    list(APPEND properties PROCESSORS ${ARG_PROCESSORS})
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${properties})
  if(label STREQUAL "unit")
    add_dependencies(palletdock_unit_tests ${name})
  endif()
endfunction()

# Every binary of the unit tests (the asan preset builds only this).
add_custom_target(palletdock_unit_tests)
# The unit tests: core and the conversion library in process.
set(palletdock_test_label unit)
foreach(dir geometry model scan localize sim planning vision docking convert cli)
  add_subdirectory(${dir})
endforeach()
set(palletdock_test_label)
if(PALLETDOCK_SANITIZE)
  return()
endif()
# palletctl, palletdockd and the deployment, as their users run them.
foreach(dir client server deploy soak fuzz docs vda5050)
  add_subdirectory(${dir})
endforeach()

if(PALLETDOCK_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
