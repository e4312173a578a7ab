# End-to-end tests of issue 36 (no record lost or mixed; no write through a symlink; bounded
# memory from small inputs; no foreign script in the page; errors that name the thing). Each
# runs tests/cli/integrity_check.sh with a MODE (the script's cases say what each checks).
foreach(_mode merge_unfinished merge_missing merge_partial lock_deleted report_lock csv_only
              no_manifest_resume no_manifest_merge overwrite_traces symlink_lock symlink_tmp
              trace_goal trace_robot trace_bomb page_escape version_full help_full stderr_closed
              golden_empty long_name trace_dir resume_rules orca_agents trace_rate bom
              region_capacity scenario_folder)
  add_test(NAME cli.integrity.${_mode}
           COMMAND sh ${CMAKE_CURRENT_LIST_DIR}/integrity_check.sh $<TARGET_FILE:swarmform>
                   ${_mode} ${CMAKE_CURRENT_BINARY_DIR}/cli_integrity/${_mode}
                   ${CMAKE_CURRENT_LIST_DIR}/../support/small.toml $<TARGET_FILE:swarmform-dev>)
  set_tests_properties(cli.integrity.${_mode} PROPERTIES LABELS "cli" TIMEOUT 120)
  # AddressSanitizer's shadow memory and quarantine add ~150 MB to any process: the memory
  # bound is the release binary's (100 MB); a sanitized build is held to 400 MB.
  if(SWARMFORM_SANITIZE OR SWARMFORM_FUZZ)
    set_property(TEST cli.integrity.${_mode} APPEND PROPERTY ENVIRONMENT
                 SWARMFORM_TEST_RSS_LIMIT_KB=409600)
  endif()
endforeach()
unset(_mode)
