# The command-line flag table and parser of palletdockd, palletctl and
# palletdock-health-probe (core/cli/flag.h). Plain C++ over Status: it sits
# below server/, client/ and deploy/, which may not depend on each other, and
# is its own target so that palletdock_core (the algorithms) does not carry it.
add_library(palletdock_cli STATIC command_line.cc flag.cc)
target_include_directories(palletdock_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(palletdock_cli PUBLIC palletdock_common)
