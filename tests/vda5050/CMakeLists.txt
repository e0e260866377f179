# The VDA 5050 agent against a real mosquitto broker and a real palletdockd,
# both started by the test on free loopback ports.
palletdock_add_test(vda5050_end_to_end_test
  vda5050_end_to_end_test.cc mosquitto_process.cc master_control.cc spec_rules.cc
  LIBS palletdock_vda5050 palletdock_server_process palletdock_client palletdock_proto)
target_compile_definitions(vda5050_end_to_end_test PRIVATE
  PALLETDOCK_VDA5050_PATH="$<TARGET_FILE:palletdock-vda5050>")
add_dependencies(vda5050_end_to_end_test palletdockd palletdock-vda5050)

# Order and instant-action validation and the verdict / docking-end mapping, in process.
palletdock_add_test(vda5050_validation_test vda5050_validation_test.cc spec_rules.cc
  LIBS palletdock_vda5050 palletdock_proto)
