palletdock_add_test(convert_test
  colour_model_adapter_test.cc
  json_io_test.cc
  localize_adapter_test.cc
  model_adapter_test.cc
  request_files_test.cc
  scan_adapter_test.cc
  LIBS palletdock_proto)
