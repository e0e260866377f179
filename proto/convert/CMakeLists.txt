# proto <-> core translation and the JSON files of docs/formats.md, part of
# palletdock_proto. With the generated code, the only place that knows
# protobuf; core never sees it.
target_sources(palletdock_proto PRIVATE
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
