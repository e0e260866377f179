# A truck's program against the installed C++ client (docs/api.md): built
# out of tree, as an integrator's project is, by tests/client's
# client.installed_package test.
#   cmake -S client/examples -B build-example -DCMAKE_PREFIX_PATH=<prefix>
#   cmake --build build-example
cmake_minimum_required(VERSION 3.22)
project(palletdock_example LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(palletdock 0.1 CONFIG REQUIRED)

add_executable(localize_and_dock localize_and_dock.cc)
target_link_libraries(localize_and_dock PRIVATE palletdock::client)
