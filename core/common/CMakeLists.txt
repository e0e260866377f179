# Status, CappedText and the option checks sit below every module, and the
# health probe needs Status (through palletdock_cli) without the algorithms'
# Ceres and OpenCV, so they are a target of their own that palletdock_core
# links.
add_library(palletdock_common STATIC status.cc capped_text.cc number_text.cc option_range.cc)
palletdock_include_root(palletdock_common core/common)
target_link_libraries(palletdock_core PUBLIC palletdock_common)
