# End-to-end tests of `swarmform report` and `--trace` (issue 12). Included by tests/CMakeLists.txt.
#   cli.report.page     run a small scenario with --trace, `swarmform report`: index.html is
#                       self-contained (no src=/href= to anything outside, no <link>), holds
#                       the tables/figures/records/players and the manifest's provenance
#   cli.report.browser  the same page in Debian's headless Chromium: screenshots of
#                       index.html#t=T1 and #t=T2, report_png_check checks every robot's pixel
#                       against the trace and that the frame changed; SKIPPED without chromium
#   cli.trace.*         --trace: option errors (exit 2), gzip traces read back by `report`
#   cli.report.campaign_page  `run` writes OUT/index.html itself after its tables (with the
#                       players of --trace), `--no-page` writes none
add_executable(report_png_check ${CMAKE_CURRENT_LIST_DIR}/report_png_check.cpp)
target_link_libraries(report_png_check PRIVATE swarmform_experiments swarmform_build_flags ZLIB::ZLIB)
set(_report_check ${CMAKE_CURRENT_LIST_DIR}/report_check.cmake)
foreach(_mode page browser trace_errors trace_gzip campaign_page)
  add_test(NAME cli.report.${_mode}
           COMMAND ${CMAKE_COMMAND} -DBIN=$<TARGET_FILE:swarmform> -DMODE=${_mode}
                   -DCHECK=$<TARGET_FILE:report_png_check>
                   -DSCENARIO=${CMAKE_CURRENT_LIST_DIR}/../support/small.toml
                   -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/cli_report/${_mode}
                   -P ${_report_check})
  set_tests_properties(cli.report.${_mode} PROPERTIES LABELS "cli" TIMEOUT 120
                       SKIP_REGULAR_EXPRESSION "SKIPPED:")
  if(_mode STREQUAL "browser")  # Chromium's rendering; not run under the sanitizers (see sweep.cmake)
    set_property(TEST cli.report.${_mode} APPEND PROPERTY LABELS browser)
    # Chromium starts three times; on a loaded 2-core machine that alone took over 120 s.
    set_tests_properties(cli.report.${_mode} PROPERTIES TIMEOUT 300)
  endif()
endforeach()
unset(_report_check)
unset(_mode)
