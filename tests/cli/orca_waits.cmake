# End-to-end tests of `swarmform-dev orca-waits` (experiments/dev/cmd_orca_waits.cpp). Included
# by tests/CMakeLists.txt; each test runs tests/cli/orca_waits_check.cmake with a MODE:
#   records    the rows' run, n, times and ratio equal the records of `swarmform run` on the
#              same scenario and seed (engine profile), and --robots selects by robot count;
#              under infeasible_orca = engine every wait is an empty set of the step before
#   bad_range  a malformed --robots: exit 2 and an error naming the option and its range
foreach(_mode records bad_range)
  add_test(NAME cli.orca_waits.${_mode}
           COMMAND ${CMAKE_COMMAND} -DBIN=$<TARGET_FILE:swarmform> -DDEV=$<TARGET_FILE:swarmform-dev>
                   -DMODE=${_mode} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/cli_orca_waits/${_mode}
                   -P ${CMAKE_CURRENT_LIST_DIR}/orca_waits_check.cmake)
  set_tests_properties(cli.orca_waits.${_mode} PROPERTIES LABELS "cli" TIMEOUT 300)
endforeach()
unset(_mode)
