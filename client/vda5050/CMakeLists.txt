# The VDA 5050 agent (docs/vda5050.md): a library (the agent, the vehicle
# interface, the simulated vehicle) and the program palletdock-vda5050.
find_package(PahoMqttCpp CONFIG REQUIRED)

add_library(palletdock_vda5050_messages STATIC)
target_sources(palletdock_vda5050_messages PRIVATE vda5050_messages.proto)
protobuf_generate(TARGET palletdock_vda5050_messages LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(palletdock_vda5050_messages PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(palletdock_vda5050_messages PUBLIC protobuf::libprotobuf)

add_library(palletdock_vda5050 STATIC
  agent.cc pallet_docking.cc pick_outcome.cc simulated_vehicle.cc vda5050_validation.cc)
palletdock_include_root(palletdock_vda5050 client/vda5050)
target_link_libraries(palletdock_vda5050 PUBLIC
  palletdock_vda5050_messages palletdock_client palletdock_proto palletdock_sim
  PahoMqttCpp::paho-mqttpp3)

add_executable(palletdock-vda5050 main.cc)
target_link_libraries(palletdock-vda5050 PRIVATE palletdock_vda5050 palletdock_cli palletdock_core)
install(TARGETS palletdock-vda5050 RUNTIME DESTINATION bin)
