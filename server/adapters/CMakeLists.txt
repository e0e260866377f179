# proto <-> core translation and the JSON files of docs/formats.md. The only
# place besides proto/ that knows protobuf; core never sees it.
add_library(palletdock_adapters STATIC
  calibration_adapter.cc
  colour_model_adapter.cc
  encoded_image_size.cc
  json_io.cc
  localize_adapter.cc
  model_adapter.cc
  path_adapter.cc
  pose_adapter.cc
  request_files.cc
  scan_adapter.cc
)
target_link_libraries(palletdock_adapters PUBLIC palletdock_core palletdock_proto protobuf::libprotobuf)
