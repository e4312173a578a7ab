# Formation shapes (issue 13): bad shapes fail at parse time as `swarmform: error: FILE:LINE:
# key 'formation.KEY': ...` with exit status 2. Included by tests/CMakeLists.txt; the test runs
# shapes_check.cmake.
add_test(NAME cli.shapes.errors
         COMMAND ${CMAKE_COMMAND} -DBIN=$<TARGET_FILE:swarmform>
                 -DDATA=${SWARMFORM_TEST_DATA_DIR}/shapes -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/cli_shapes
                 -P ${CMAKE_CURRENT_LIST_DIR}/shapes_check.cmake)
set_tests_properties(cli.shapes.errors PROPERTIES LABELS "cli" TIMEOUT 120)
