cmake_minimum_required(VERSION 3.22)
project(palletdock VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PALLETDOCK_BUILD_TESTS "Build the unit/integration tests" ON)
option(PALLETDOCK_BUILD_BENCHMARKS "Build the Google Benchmark executables" ON)
# CI builds with -Werror (.ci/run); a developer's build only warns.
option(PALLETDOCK_WERROR "Treat compiler warnings as errors" OFF)
# AddressSanitizer and UndefinedBehaviorSanitizer (the "asan" preset) over
# core, the conversion library and the unit tests only: the server, the
# clients and their loopback tests are left out, since instrumenting them
# would double CI's time and their inputs have the fuzz targets
# (tests/fuzz, which run instrumented with clang).
option(PALLETDOCK_SANITIZE "ASan + UBSan build of core and the unit tests" OFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
find_package(prometheus-cpp CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
# The /metrics and fleet-page listener (server/http_endpoint.h).
pkg_check_modules(MICROHTTPD REQUIRED IMPORTED_TARGET libmicrohttpd)
find_package(Threads REQUIRED)

add_compile_options(-Wall -Wextra -Wno-unused-parameter)
if(PALLETDOCK_WERROR)
  add_compile_options(-Werror)
endif()
if(PALLETDOCK_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# palletdock_include_root(TARGET DIR...): TARGET's public include root holds
# only the DIRs of the source tree (symbolic links under the build tree), so
# that includes keep their "core/localize/localizer.h" form while the build
# enforces the layers of docs/design.md: a file can include only what the
# targets it links export (core cannot include proto/ or server/, the server
# cannot include core/sim).
function(palletdock_include_root target)
  set(root ${PROJECT_BINARY_DIR}/include/${target})
  file(REMOVE_RECURSE ${root})  # removes the links, never what they point to
  foreach(dir ${ARGN})
    get_filename_component(parent ${root}/${dir} DIRECTORY)
    file(MAKE_DIRECTORY ${parent})
    file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${dir} ${root}/${dir} SYMBOLIC)
  endforeach()
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${root}>)
endfunction()

add_subdirectory(core)
add_subdirectory(proto)
if(NOT PALLETDOCK_SANITIZE)
  add_subdirectory(server)
  add_subdirectory(client)
  add_subdirectory(deploy)
endif()

if(PALLETDOCK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
