# The algorithms. No gRPC or protobuf here: Eigen, OpenCV and Ceres only.
add_library(palletdock_core STATIC)
target_include_directories(palletdock_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(palletdock_core PUBLIC Eigen3::Eigen Ceres::ceres ${OpenCV_LIBS})
target_include_directories(palletdock_core PUBLIC ${OpenCV_INCLUDE_DIRS})

# Each module adds its own sources, so modules can grow independently.
foreach(module common geometry model scan localize sim planning vision docking)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

# Not part of palletdock_core: see cli/CMakeLists.txt.
add_subdirectory(cli)
