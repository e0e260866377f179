# proto <-> core translation and the JSON files of docs/formats.md, part of
# palletdock_proto. With the generated code, the only place that knows
# protobuf; core never sees it.
target_sources(palletdock_proto PRIVATE
  calibration_adapter.cc
  call_model.cc
  colour_model_adapter.cc
  diagnostics_adapter.cc
  docking_adapter.cc
  encoded_image_size.cc
  image_decoding.cc
  json_io.cc
  localize_adapter.cc
  localize_call.cc
  model_adapter.cc
  path_adapter.cc
  pose_adapter.cc
  request_files.cc
  ros_message_request.cc
  scan_adapter.cc
  scan_limits.cc
  vehicle_adapter.cc
)

# The conversion of the simulator's results (palletctl simulate-dock), apart
# so that palletdock_proto, which palletdockd links, needs no simulator.
add_library(palletdock_proto_sim STATIC sim/docking_summary_adapter.cc)
target_link_libraries(palletdock_proto_sim PUBLIC palletdock_proto palletdock_sim)
