# proto/convert: the conversions, JSON files and image headers of
# docs/formats.md, one test file per file tested.
palletdock_add_test(convert_test
  calibration_adapter_test.cc
  call_model_test.cc
  colour_model_adapter_test.cc
  docking_adapter_test.cc
  encoded_image_size_test.cc
  image_decoding_test.cc
  json_io_test.cc
  localize_adapter_test.cc
  localize_call_test.cc
  model_adapter_test.cc
  path_adapter_test.cc
  request_files_test.cc
  scan_adapter_test.cc
  LIBS palletdock_proto)
