# docs/design.md's counted figures (the structure picture's lines and
# #include counts, the number of tests) against the tree: design_figures.py
# counts them, --write puts them into the page.
find_program(PALLETDOCK_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(PALLETDOCK_PYTHON3 python3)
add_test(NAME docs.design_figures
         COMMAND ${PALLETDOCK_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/design_figures.py
                 ${PROJECT_SOURCE_DIR} --check --build ${PROJECT_BINARY_DIR})
set_tests_properties(docs.design_figures PROPERTIES TIMEOUT 120 LABELS docs)
