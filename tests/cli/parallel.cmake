# The README's GNU parallel recipe, run for real (issue 10): tests/cli/parallel_check.sh.
add_test(NAME cli.cluster.gnu_parallel
         COMMAND sh ${CMAKE_CURRENT_LIST_DIR}/parallel_check.sh $<TARGET_FILE:swarmform>
                 ${CMAKE_CURRENT_BINARY_DIR}/cli_parallel)
set_tests_properties(cli.cluster.gnu_parallel PROPERTIES LABELS "cli" TIMEOUT 180)
