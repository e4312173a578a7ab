# Script mode (cmake -P) body of cli.shapes.errors (shapes.cmake): BIN, DATA, WORK_DIR.

# tests/CMakeLists.txt includes every tests/cli/*.cmake at configure time: this file is a
# script, not a test list, so it does nothing unless run with -P.
if(NOT CMAKE_SCRIPT_MODE_FILE)
  return()
endif()
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})

# Runs `swarmform run DATA/file --out WORK_DIR/file`; expects exit 2 and `text` in stderr.
function(expect_error file text)
  execute_process(COMMAND ${BIN} run ${DATA}/${file} --out ${WORK_DIR}/${file}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE o ERROR_VARIABLE e)
  if(NOT rc STREQUAL "2")
    message(FATAL_ERROR "${file}: exit ${rc}, expected 2\nstdout: ${o}\nstderr: ${e}")
  endif()
  string(FIND "${e}" "swarmform: error: ${DATA}/${file}:${text}" at)
  if(at LESS 0)
    message(FATAL_ERROR "${file}: stderr lacks 'swarmform: error: FILE:${text}':\n${e}")
  endif()
  message("ok: ${file}\n    ${e}")
endfunction()

expect_error(arc-radius-too-small.toml
             "6: key 'formation.arc_radius_m': value 6 is out of range, allowed [7, 1000000000]")
expect_error(arc-closes.toml "6: key 'formation.arc_radius_m': formation.arc_radius_m = 9: the arc closes after 11 rows")
expect_error(wedge-too-narrow.toml "6: key 'formation.wedge_angle_deg': shape \"wedge\": two places of rows 0..5")
expect_error(arc-too-wide.toml "7: key 'formation.arc_radius_m': shape \"arc\": neighbouring places (")
expect_error(path-one-point.toml "6: key 'formation.path': has 1 points (allowed: 2 to 1000 waypoints")
expect_error(path-zero-segment.toml "7: key 'formation.path': segment 1 from [0, 10] to [0, 10] has zero length")
expect_error(path-corner-too-sharp.toml "7: key 'formation.path': shape \"path\": two places of rows 0..11 (40 robots + 2 rows) are ")
expect_error(path-corner-radius-too-large.toml "8: key 'formation.path_corner_radius_m': formation.path_corner_radius_m = 20: the rounded corners need 8.28427 m of segment 0")
expect_error(reorganise-arc-key-without-arc.toml "8: key 'reorganise.arc_radius_m': only allowed with shape = \"arc\" (the shape after the reorganisation is \"column\")")
