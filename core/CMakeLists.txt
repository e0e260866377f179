# The algorithms. No gRPC or protobuf here: Eigen, OpenCV and Ceres only.
# Each module adds its own sources, so modules can grow independently.
set(palletdock_core_modules common geometry model scan localize planning vision docking)
add_library(palletdock_core STATIC)
list(TRANSFORM palletdock_core_modules PREPEND core/ OUTPUT_VARIABLE module_dirs)
palletdock_include_root(palletdock_core ${module_dirs})
target_link_libraries(palletdock_core PUBLIC Eigen3::Eigen Ceres::ceres ${OpenCV_LIBS})
target_include_directories(palletdock_core PUBLIC ${OpenCV_INCLUDE_DIRS})
foreach(module ${palletdock_core_modules})
  add_subdirectory(${module})
endforeach()

# The simulator (scenes, LIDAR and camera rendering, vehicle models, the
# closed-loop docking simulation): for the tests, the benchmarks and
# palletctl's simulate commands. palletdockd does not link it.
add_library(palletdock_sim STATIC)
palletdock_include_root(palletdock_sim core/sim)
target_link_libraries(palletdock_sim PUBLIC palletdock_core)
add_subdirectory(sim)

# The command-line flags of the three programs: its own target (cli/CMakeLists.txt).
add_subdirectory(cli)
