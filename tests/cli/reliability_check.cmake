# Check script of the reliability tests (registered by tests/cli/reliability.cmake).
# Run as: cmake -DBIN=<swarmform> -DMODE=<mode> -DWORK_DIR=<dir> -P reliability_check.cmake
if(NOT CMAKE_SCRIPT_MODE_FILE)
  return()  # tests/CMakeLists.txt includes every tests/cli/*.cmake: this one is a script
endif()
cmake_policy(VERSION 3.22)
foreach(_var BIN MODE WORK_DIR)
  if(NOT DEFINED ${_var})
    message(FATAL_ERROR "reliability_check.cmake: -D${_var}=... is required")
  endif()
endforeach()
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})
set(W "${WORK_DIR}")
set(B "'${BIN}'")
set(quick_run "${B} run example-explicit --quick --quiet --no-figures")

set(expect_rc 2)
if(MODE STREQUAL "full_show")
  set(script "${B} show level-1 > /dev/full")
  set(expect_err "swarmform: error: .*write error")
elseif(MODE STREQUAL "full_list")
  set(script "${B} list > /dev/full")
  set(expect_err "swarmform: error: .*write error")
elseif(MODE STREQUAL "full_run")
  set(script "${quick_run} --out '${W}/out' > /dev/full")
  set(expect_err "swarmform: error: .*write error")
elseif(MODE STREQUAL "full_reproduce")
  set(script "${B} reproduce --quick --quiet --no-figures --out '${W}/out' > /dev/full")
  set(expect_err "swarmform: error: .*write error")
elseif(MODE STREQUAL "full_movement")
  set(script "${B} movement --robots 10 --steps 5 > /dev/full")
  set(expect_err "swarmform: error: .*write error")
elseif(MODE STREQUAL "full_merge")
  set(script "${quick_run} --out '${W}/shard' > /dev/null && ${B} merge '${W}/shard' --quiet --no-figures --out '${W}/merged' > /dev/full")
  set(expect_err "swarmform: error: .*write error")
elseif(MODE STREQUAL "lock")
  # P1: a long campaign (minutes), killed once P2 has been refused. P2 starts once P1 has
  # written its name into the lock file, so the test does not depend on timing.
  set(script [=[
BIN="$1"; W="$2"
"$BIN" reproduce --quiet --jobs 1 --no-figures --out "$W/out" & p1=$!
i=0
while ! grep -q "pid" "$W/out/.swarmform.lock" 2>/dev/null; do
  i=$((i + 1)); [ $i -gt 600 ] && { kill $p1; echo "P1 never took the lock" >&2; exit 9; }
  sleep 0.1
done
"$BIN" run example-explicit --quick --quiet --resume --out "$W/out"; rc=$?
kill $p1; wait $p1 2>/dev/null
echo "P1 pid $p1" >&2
exit $rc
]=])
  set(script_args "${BIN}" "${W}")
  set(expect_err "swarmform: error: output folder '.*/out' is in use by another swarmform process \\(pid ([0-9]+) on host [^,]+, since")
elseif(MODE STREQUAL "seed_negative")
  set(script "${quick_run} --seed -1 --out '${W}/out'")
  set(expect_err "--seed '-1' is not an integer in \\[0, 18446744073709551615\\]")
elseif(MODE STREQUAL "seed_too_large")
  set(script "${quick_run} --seed 18446744073709551616 --out '${W}/out'")
  set(expect_err "--seed '18446744073709551616' is not an integer")
elseif(MODE STREQUAL "scenario_dir")
  set(script "${B} run '${W}' --quiet --out '${W}/out'")
  set(expect_err "swarmform: error: .*${MODE}: is a directory, not a scenario file")
elseif(MODE STREQUAL "scenario_device")
  set(script "${B} run /dev/zero --quiet --out '${W}/out'")
  set(expect_err "swarmform: error: /dev/zero: .*larger than 16 MiB")
elseif(MODE STREQUAL "merge_no_overwrite")
  set(script "${quick_run} --out '${W}/shard' > /dev/null && ${quick_run} --out '${W}/merged' > /dev/null && ${B} merge '${W}/shard' --quiet --no-figures --out '${W}/merged'")
  set(expect_err "'.*/merged' already holds records: pass --overwrite")
else()
  message(FATAL_ERROR "unknown MODE ${MODE}")
endif()

execute_process(COMMAND sh -c "${script}" sh ${script_args}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc STREQUAL "${expect_rc}")
  message(FATAL_ERROR "${MODE}: exit status ${rc}, expected ${expect_rc}\nstderr:\n${err}")
endif()
if(NOT err MATCHES "${expect_err}")
  message(FATAL_ERROR "${MODE}: stderr does not match '${expect_err}':\n${err}")
endif()
if(MODE STREQUAL "lock")
  set(holder "${CMAKE_MATCH_1}")
  if(NOT err MATCHES "P1 pid ${holder}\n")
    message(FATAL_ERROR "lock: the message names pid ${holder}, the holder was:\n${err}")
  endif()
endif()
message(STATUS "${MODE}: exit ${rc}, ${err}")
