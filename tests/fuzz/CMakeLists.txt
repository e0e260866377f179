# Fuzz targets, one per input surface. Each defines LLVMFuzzerTestOneInput over
# the product's own parsing and validation code. Built two ways:
#  - in the normal build: with replay_main.cc, replaying the seed corpus and
#    the regression inputs as ctest tests (fuzz_replay_<target>), and a ctest
#    test (label fuzz) that builds the clang tree and fuzzes each target briefly;
#  - with PALLETDOCK_FUZZ=ON and clang (the "fuzz" preset, run-fuzzers.sh):
#    libFuzzer binaries with AddressSanitizer and UndefinedBehaviorSanitizer.
option(PALLETDOCK_FUZZ "Build the libFuzzer targets (clang) instead of the replay tests" OFF)

set(PALLETDOCK_FUZZ_TARGETS
  localize_request_json
  localize_call_proto
  image
  calibration_json
  model_json
  plan_call_json
  server_config_json
  dock_request_proto)

if(NOT PALLETDOCK_FUZZ)
  add_library(palletdock_fuzz_replay_driver STATIC replay_main.cc scratch_file.cc)
  target_include_directories(palletdock_fuzz_replay_driver PUBLIC ${PROJECT_SOURCE_DIR})
  foreach(target ${PALLETDOCK_FUZZ_TARGETS})
    add_executable(${target}_replay ${target}_fuzzer.cc)
    target_link_libraries(${target}_replay PRIVATE palletdock_fuzz_replay_driver palletdock_server)
    set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${target})
      list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${target})
    endif()
    add_test(NAME fuzz_replay_${target} COMMAND ${target}_replay ${inputs})
    set_tests_properties(fuzz_replay_${target} PROPERTIES LABELS "fuzz-replay" TIMEOUT 120)
  endforeach()

  # Builds the clang tree in a sub-directory over this build's libraries and
  # fuzzes every target for 10 s. Fails when clang or libFuzzer is missing:
  # deploy/install-deps.sh installs them, so that is a broken setup.
  add_test(NAME fuzz_short_run
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run-fuzzers.sh
      --prebuilt ${CMAKE_BINARY_DIR} --build-dir ${CMAKE_BINARY_DIR}/fuzz-clang 10)
  set_tests_properties(fuzz_short_run PROPERTIES LABELS "fuzz" TIMEOUT 900 PROCESSORS 2)
  return()
endif()

# The clang fuzzing tree. Compiling all of core with the sanitizers takes far
# longer than a CI run may (Ceres and Eigen heavy files: minutes each), so only
# the code on the input paths is compiled here, instrumented; everything else
# (the localizer, the colour filter's internals, generated protobuf code) is
# linked from the gcc-built archives of a normal build of the same tree, which
# the instrumented objects take precedence over. Fuzzing feedback and ASan
# checks therefore cover the parsing and validation code, not the algorithms.
set(PALLETDOCK_FUZZ_PREBUILT_DIR "${PROJECT_SOURCE_DIR}/build" CACHE PATH
    "A normal (gcc) build of this tree whose libraries the fuzz targets link")
set(prebuilt ${PALLETDOCK_FUZZ_PREBUILT_DIR})
set(archives
  ${prebuilt}/server/libpalletdock_server.a
  ${prebuilt}/proto/libpalletdock_grpc.a
  ${prebuilt}/proto/libpalletdock_proto.a
  ${prebuilt}/proto/libpalletdock_messages.a
  ${prebuilt}/core/libpalletdock_core.a
  ${prebuilt}/core/cli/libpalletdock_cli.a
  ${prebuilt}/core/common/libpalletdock_common.a)
foreach(archive ${archives})
  if(NOT EXISTS ${archive})
    message(FATAL_ERROR "PALLETDOCK_FUZZ: ${archive} is missing: build the normal tree first "
                        "(cmake --preset release && cmake --build --preset release "
                        "--target palletdock_server) or set PALLETDOCK_FUZZ_PREBUILT_DIR")
  endif()
endforeach()

set(instrument -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
               -fno-omit-frame-pointer -O1 -gline-tables-only)
set(sanitize_link -fsanitize=fuzzer,address,undefined)

add_library(palletdock_fuzz_instrumented OBJECT
  ${PROJECT_SOURCE_DIR}/proto/convert/calibration_adapter.cc
  ${PROJECT_SOURCE_DIR}/proto/convert/call_model.cc
  ${PROJECT_SOURCE_DIR}/proto/convert/encoded_image_size.cc
  ${PROJECT_SOURCE_DIR}/proto/convert/image_decoding.cc
  ${PROJECT_SOURCE_DIR}/proto/convert/json_io.cc
  ${PROJECT_SOURCE_DIR}/proto/convert/localize_adapter.cc
  ${PROJECT_SOURCE_DIR}/proto/convert/localize_call.cc
  ${PROJECT_SOURCE_DIR}/proto/convert/model_adapter.cc
  ${PROJECT_SOURCE_DIR}/proto/convert/path_adapter.cc
  ${PROJECT_SOURCE_DIR}/proto/convert/pose_adapter.cc
  ${PROJECT_SOURCE_DIR}/proto/convert/request_files.cc
  ${PROJECT_SOURCE_DIR}/proto/convert/scan_adapter.cc
  ${PROJECT_SOURCE_DIR}/proto/convert/scan_limits.cc
  ${PROJECT_SOURCE_DIR}/proto/convert/vehicle_adapter.cc
  ${PROJECT_SOURCE_DIR}/server/dock_handler.cc
  ${PROJECT_SOURCE_DIR}/server/localize_handler.cc
  ${PROJECT_SOURCE_DIR}/server/plan_path_handler.cc
  ${PROJECT_SOURCE_DIR}/server/request_limits.cc
  ${PROJECT_SOURCE_DIR}/server/server_options.cc
  ${PROJECT_SOURCE_DIR}/core/common/status.cc
  ${PROJECT_SOURCE_DIR}/core/model/builtin_models.cc
  ${PROJECT_SOURCE_DIR}/core/model/pallet_model.cc
  ${PROJECT_SOURCE_DIR}/core/scan/laser_scan.cc
  ${PROJECT_SOURCE_DIR}/core/localize/localizer_options.cc
  ${PROJECT_SOURCE_DIR}/core/vision/camera_calibration.cc
  ${PROJECT_SOURCE_DIR}/core/planning/docking_goal.cc
  ${PROJECT_SOURCE_DIR}/core/planning/path_solver.cc
  ${PROJECT_SOURCE_DIR}/core/planning/vehicle_limits.cc
  ${PROJECT_SOURCE_DIR}/core/planning/velocity_profile.cc
  scratch_file.cc)
target_include_directories(palletdock_fuzz_instrumented PUBLIC
  ${PROJECT_SOURCE_DIR} ${prebuilt}/proto ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(palletdock_fuzz_instrumented PRIVATE PROJECT_VERSION="${PROJECT_VERSION}")
target_compile_options(palletdock_fuzz_instrumented PUBLIC ${instrument})
target_link_libraries(palletdock_fuzz_instrumented PUBLIC
  Eigen3::Eigen Ceres::ceres ${OpenCV_LIBS} protobuf::libprotobuf gRPC::grpc++
  prometheus-cpp::core Threads::Threads)

add_custom_target(palletdock_fuzzers)
foreach(target ${PALLETDOCK_FUZZ_TARGETS})
  # Linking the object library links its objects, ahead of the archives.
  add_executable(${target}_fuzzer ${target}_fuzzer.cc)
  target_link_libraries(${target}_fuzzer PRIVATE
    palletdock_fuzz_instrumented ${sanitize_link}
    -Wl,--start-group ${archives} -Wl,--end-group
    gRPC::grpc++ gRPC::grpc++_reflection prometheus-cpp::pull prometheus-cpp::core
    Ceres::ceres ${OpenCV_LIBS} protobuf::libprotobuf Threads::Threads)
  target_compile_options(${target}_fuzzer PRIVATE -fsanitize=fuzzer)
  add_dependencies(palletdock_fuzzers ${target}_fuzzer)
endforeach()
