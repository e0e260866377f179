# The wire API and, through protobuf's JSON mapping, the JSON file formats of
# docs/formats.md. Generated headers are included as "palletdock/v1/xxx.pb.h".
#
# palletdock_messages: the generated messages of every palletdock.v1 file
# (the service's too: its .pb.cc holds messages only), on protobuf alone, so
# that the installed C++ client (client/CMakeLists.txt) carries no core.
#
# palletdock_proto: those messages and, in convert/, the proto <-> core
# conversion that the server and the client share. It knows protobuf but not
# gRPC, so palletctl --local and the tests use it without a channel.
add_library(palletdock_messages STATIC)
set(palletdock_proto_files
  palletdock/v1/geometry.proto
  palletdock/v1/scan.proto
  palletdock/v1/model.proto
  palletdock/v1/localize.proto
  palletdock/v1/sim.proto
  palletdock/v1/planning.proto
  palletdock/v1/calibration.proto
  palletdock/v1/colour_model.proto
  palletdock/v1/palletdock_service.proto
)
target_sources(palletdock_messages PRIVATE ${palletdock_proto_files})
protobuf_generate(TARGET palletdock_messages LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(palletdock_messages PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}>)
target_link_libraries(palletdock_messages PUBLIC protobuf::libprotobuf)

add_library(palletdock_proto STATIC)
target_link_libraries(palletdock_proto PUBLIC palletdock_messages palletdock_core)
palletdock_include_root(palletdock_proto proto/convert)
add_subdirectory(convert)

# The gRPC services (the stubs of palletdock.v1 and the standard
# grpc.health.v1) and palletdockd's config file, apart so that
# palletdock_proto stays free of gRPC.
add_library(palletdock_grpc STATIC)
target_sources(palletdock_grpc PRIVATE
  palletdock/v1/server_config.proto
  grpc/health/v1/health.proto
)
protobuf_generate(TARGET palletdock_grpc LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
protobuf_generate(TARGET palletdock_grpc LANGUAGE grpc
  PROTOS palletdock/v1/palletdock_service.proto grpc/health/v1/health.proto
  GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
  PLUGIN "protoc-gen-grpc=\$<TARGET_FILE:gRPC::grpc_cpp_plugin>"
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(palletdock_grpc PUBLIC palletdock_messages gRPC::grpc++ protobuf::libprotobuf)
