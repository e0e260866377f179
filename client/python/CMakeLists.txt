# The Python client package `palletdock` (see palletdock/__init__.py), put
# together in ${CMAKE_BINARY_DIR}/python at build time: its sources, and the
# message and stub modules generated from proto/ with protoc --python_out and
# Debian's grpc_python_plugin (protobuf-compiler-grpc), which match Debian's
# python3-protobuf and python3-grpcio. Put that directory on PYTHONPATH, or
# `cmake --install` it.
find_program(PALLETDOCK_GRPC_PYTHON_PLUGIN grpc_python_plugin)
if(NOT PALLETDOCK_GRPC_PYTHON_PLUGIN)
  message(WARNING "grpc_python_plugin not found (Debian package protobuf-compiler-grpc): "
                  "the Python client is not built")
  return()
endif()

set(python_out ${CMAKE_BINARY_DIR}/python)
set(proto_dir ${PROJECT_SOURCE_DIR}/proto)
# Every palletdock.v1 file, so that a new one (imported by the service) can
# never be missing from the package.
file(GLOB proto_paths CONFIGURE_DEPENDS ${proto_dir}/palletdock/v1/*.proto)
set(protos)
foreach(path ${proto_paths})
  get_filename_component(name ${path} NAME_WE)
  list(APPEND protos ${name})
endforeach()

set(generated)
set(proto_files)
foreach(name ${protos})
  list(APPEND proto_files ${proto_dir}/palletdock/v1/${name}.proto)
  list(APPEND generated ${python_out}/palletdock/v1/${name}_pb2.py)
endforeach()
list(APPEND generated ${python_out}/palletdock/v1/palletdock_service_pb2_grpc.py)
add_custom_command(
  OUTPUT ${generated}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${python_out}
  COMMAND protobuf::protoc -I ${proto_dir} --python_out=${python_out}
          ${proto_files}
  COMMAND protobuf::protoc -I ${proto_dir} --grpc_python_out=${python_out}
          --plugin=protoc-gen-grpc_python=${PALLETDOCK_GRPC_PYTHON_PLUGIN}
          ${proto_dir}/palletdock/v1/palletdock_service.proto
  COMMAND ${CMAKE_COMMAND} -E touch ${python_out}/palletdock/v1/__init__.py
  DEPENDS ${proto_files}
  COMMENT "Generating the Python modules of palletdock.v1")

# grpc.health.v1 would generate a Python package `grpc.health.v1`, which the
# grpc package itself shadows (Debian has no grpcio-health-checking), so the
# file is compiled from a copy at palletdock/health/v1/: the module moves, the
# wire names (package grpc.health.v1) stay.
set(health_src ${CMAKE_CURRENT_BINARY_DIR}/health_proto/palletdock/health/v1/health.proto)
set(health_out ${python_out}/palletdock/health/v1/health_pb2.py
               ${python_out}/palletdock/health/v1/health_pb2_grpc.py)
add_custom_command(
  OUTPUT ${health_out}
  COMMAND ${CMAKE_COMMAND} -E copy ${proto_dir}/grpc/health/v1/health.proto ${health_src}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${python_out}
  COMMAND protobuf::protoc -I ${CMAKE_CURRENT_BINARY_DIR}/health_proto --python_out=${python_out}
          --grpc_python_out=${python_out}
          --plugin=protoc-gen-grpc_python=${PALLETDOCK_GRPC_PYTHON_PLUGIN} ${health_src}
  COMMAND ${CMAKE_COMMAND} -E touch ${python_out}/palletdock/health/__init__.py
          ${python_out}/palletdock/health/v1/__init__.py
  DEPENDS ${proto_dir}/grpc/health/v1/health.proto
  COMMENT "Generating the Python modules of grpc.health.v1 (as palletdock.health.v1)")

set(sources __init__.py client.py request_files.py)
set(copied)
foreach(file ${sources})
  add_custom_command(
    OUTPUT ${python_out}/palletdock/${file}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/palletdock/${file}
            ${python_out}/palletdock/${file}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/palletdock/${file})
  list(APPEND copied ${python_out}/palletdock/${file})
endforeach()

add_custom_target(palletdock_python ALL DEPENDS ${generated} ${health_out} ${copied})
set(PALLETDOCK_PYTHON_DIR ${python_out} CACHE INTERNAL "PYTHONPATH of the palletdock package")

# Debian's python3 looks in /usr/lib/python3/dist-packages; with another
# prefix, point PYTHONPATH at ${prefix}/lib/python3/dist-packages.
set(PALLETDOCK_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
    "Where `cmake --install` puts the palletdock Python package (relative to the prefix)")
install(DIRECTORY ${python_out}/palletdock DESTINATION ${PALLETDOCK_PYTHON_INSTALL_DIR}
        COMPONENT python PATTERN __pycache__ EXCLUDE)
