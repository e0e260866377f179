foreach(name palletctl_localize_test palletctl_plan_test palletctl_vision_test
        palletctl_model_fit_test palletctl_ros_scan_test palletctl_cli_frictions_test)
  palletdock_add_test(${name} ${name}.cc LIBS palletdock_proto)
  target_compile_definitions(${name} PRIVATE PALLETCTL_PATH="$<TARGET_FILE:palletctl>"
                                             PALLETDOCK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(${name} palletctl)
endforeach()
target_compile_definitions(palletctl_cli_frictions_test PRIVATE
                           PALLETDOCKD_PATH="$<TARGET_FILE:palletdockd>"
                           PALLETDOCK_VERSION="${PROJECT_VERSION}")
add_dependencies(palletctl_cli_frictions_test palletdockd)

# The docking pictures, dock --simulate --plot against the built palletdockd.
palletdock_add_test(palletctl_plot_test palletctl_plot_test.cc
  ${PROJECT_SOURCE_DIR}/client/palletctl/localize_plot.cc
  LIBS palletdock_server_process palletdock_client palletdock_proto)
# localize --plot's pictures stay in the build tree as the test's artefacts
# (docs/images/localize-plot-rejected.png is one).
set(localize_plot_artefacts ${CMAKE_CURRENT_BINARY_DIR}/localize-plot)
file(MAKE_DIRECTORY ${localize_plot_artefacts})
target_compile_definitions(palletctl_plot_test PRIVATE
                           PALLETDOCK_PLOT_ARTEFACTS="${localize_plot_artefacts}")
target_compile_definitions(palletctl_plot_test PRIVATE PALLETCTL_PATH="$<TARGET_FILE:palletctl>"
                                                       PALLETDOCKD_PATH="$<TARGET_FILE:palletdockd>")
add_dependencies(palletctl_plot_test palletctl palletdockd)

palletdock_add_test(resumable_dock_stream_test resumable_dock_stream_test.cc LIBS palletdock_client)
palletdock_add_test(metrics_scrape_test metrics_scrape_test.cc LIBS palletdock_client)

# The Python client package against a real palletdockd. Debian's python3
# first: python3-grpcio and python3-protobuf install there.
if(TARGET palletdock_python)
  find_program(PALLETDOCK_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
  find_program(PALLETDOCK_PYTHON3 python3)
  add_test(NAME client.python
           COMMAND ${PALLETDOCK_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/python_client_test.py
                   $<TARGET_FILE:palletdockd> ${PROJECT_SOURCE_DIR})
  set_tests_properties(client.python PROPERTIES TIMEOUT 300
                       ENVIRONMENT "PYTHONPATH=${PALLETDOCK_PYTHON_DIR}")
endif()
# The emulated network of the simulated truck (delays, order, loss).
palletdock_add_test(network_emulation_test network_emulation_test.cc)
# palletctl simulate-scan's command, in process.
palletdock_add_test(simulate_scan_command_test simulate_scan_command_test.cc
  ${PROJECT_SOURCE_DIR}/client/palletctl/simulate_scan_command.cc
  ${PROJECT_SOURCE_DIR}/client/palletctl/command_line.cc
  LIBS palletdock_proto palletdock_cli)

# The fleet page in headless Chromium (Debian's chromium and chromium-driver,
# deploy/install-deps.sh) against a real palletdockd docking a simulated
# truck; screenshots stay in the build tree as the test's artefacts.
find_program(PALLETDOCK_CHROMIUM chromium)
find_program(PALLETDOCK_CHROMEDRIVER chromedriver)
find_program(PALLETDOCK_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
set(fleet_page_artefacts ${CMAKE_CURRENT_BINARY_DIR}/fleet-page)
file(MAKE_DIRECTORY ${fleet_page_artefacts})
if(PALLETDOCK_CHROMIUM AND PALLETDOCK_CHROMEDRIVER AND PALLETDOCK_PYTHON3)
  add_test(NAME client.fleet_page_browser
           COMMAND ${PALLETDOCK_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/fleet_page_browser_test.py
                   $<TARGET_FILE:palletdockd> $<TARGET_FILE:palletctl> ${fleet_page_artefacts})
else()
  add_test(NAME client.fleet_page_browser
           COMMAND sh -c "echo 'chromium or chromedriver not found: run deploy/install-deps.sh' >&2; exit 1")
endif()
set_tests_properties(client.fleet_page_browser PROPERTIES TIMEOUT 300)

# `cmake --install` of this build tree into a prefix inside it, then
# client/examples built out of tree against that prefix alone
# (find_package(palletdock CONFIG), palletdock::client) and run against the
# installed palletdockd. About 40 s, most of it compiling the example.
if(PALLETDOCK_PYTHON3)
  add_test(NAME client.installed_package
           COMMAND ${PALLETDOCK_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/installed_package_test.py
                   ${CMAKE_COMMAND} ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/installed-package
                   "${CMAKE_CXX_COMPILER_LAUNCHER}")
  set_tests_properties(client.installed_package PROPERTIES TIMEOUT 600)
endif()

# Site models end to end: localize --model, dock --model, palletdockd
# --model-file and models.files.
palletdock_add_test(palletctl_site_model_test palletctl_site_model_test.cc
  LIBS palletdock_server_process palletdock_client palletdock_proto)
target_compile_definitions(palletctl_site_model_test PRIVATE
  PALLETCTL_PATH="$<TARGET_FILE:palletctl>" PALLETDOCKD_PATH="$<TARGET_FILE:palletdockd>"
  PALLETDOCK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(palletctl_site_model_test palletctl palletdockd)

# The error messages and small inconsistencies of issue 29, each as a user
# meets it (palletctl and palletdockd as built).
palletdock_add_test(palletctl_error_messages_test palletctl_error_messages_test.cc
  LIBS palletdock_server_process palletdock_client palletdock_proto)
target_compile_definitions(palletctl_error_messages_test PRIVATE
  PALLETCTL_PATH="$<TARGET_FILE:palletctl>" PALLETDOCKD_PATH="$<TARGET_FILE:palletdockd>")
add_dependencies(palletctl_error_messages_test palletctl palletdockd)
