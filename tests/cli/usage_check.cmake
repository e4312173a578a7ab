# Script mode (cmake -P) body of the tests in usage.cmake: BIN (swarmform), DEV (swarmform-dev),
# MODE, WORK_DIR.

# tests/CMakeLists.txt includes every tests/cli/*.cmake at configure time: this file is a
# script, not a test list, so it does nothing unless run with -P.
if(NOT CMAKE_SCRIPT_MODE_FILE)
  return()
endif()
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})
set(verbs "list, merge, report, reproduce, run, show, study, sweep")
set(dev_verbs "assign, bench-compare, bench-history, orca, orca-waits, science-check, step-bench")

# Runs ARGN, expects exit status `code` and `text` at the start of a line of stderr (code 2) or
# anywhere in stdout (code 0).
function(expect code text)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE o ERROR_VARIABLE e
                  WORKING_DIRECTORY ${WORK_DIR})
  if(NOT rc STREQUAL "${code}")
    message(FATAL_ERROR "${ARGN}: exit ${rc}, expected ${code}\nstdout: ${o}\nstderr: ${e}")
  endif()
  if(code EQUAL 0)
    set(hay "${o}")
  else()
    set(hay "${e}")
    if(NOT e MATCHES "^swarmform: error: ")
      message(FATAL_ERROR "${ARGN}: stderr does not start with 'swarmform: error: ':\n${e}")
    endif()
  endif()
  string(FIND "${hay}" "${text}" at)
  if(at LESS 0)
    message(FATAL_ERROR "${ARGN}: output lacks '${text}':\nstdout: ${o}\nstderr: ${e}")
  endif()
  message("ok (exit ${rc}): ${ARGN}\n    ${e}")
  set(last_out "${o}" PARENT_SCOPE)
endfunction()

if(MODE STREQUAL "errors")
  # A moving formation faster than v_max (issue 13): FILE:LINE: key, exit 2.
  file(WRITE ${WORK_DIR}/fast.toml "name = \"fast\"\n[robots]\ngenerator = \"disc\"\ncount = 4\n[motion]\nwaypoints = [[5.0, 0.0]]\nspeed_mps = 1.2\n")
  expect(2 "swarmform: error: fast.toml:7: key 'motion.speed_mps': value 1.2 is out of range, allowed (0, 1.1"
         ${BIN} run fast.toml --quiet --out fast-out)
  # A table header toml++ asserts on without NDEBUG (issue 36; experiments/src/toml.hpp): the
  # parse error with the file and line, exit 2, in every build type.
  file(WRITE ${WORK_DIR}/keyless.toml "name = \"k\"\n[[[x]]]\n")
  expect(2 "swarmform: error: keyless.toml:2:" ${BIN} run keyless.toml --quiet --out keyless-out)
  expect(2 "swarmform: error: no command given; commands: ${verbs}" ${BIN})
  expect(2 "swarmform: error: unknown command 'bogus'; commands: ${verbs}" ${BIN} bogus)
  expect(2 "swarmform: error: unknown option '--bogus' (a command's options go after it); commands: ${verbs}"
         ${BIN} --bogus)
  expect(2 "swarmform: error: run: The following argument was not expected: --bogus (see `swarmform run --help`)"
         ${BIN} run level-1 --bogus)
  expect(2 "swarmform: error: run: FILE is required" ${BIN} run)
  expect(2 "swarmform: error: run: --jobs: --jobs '0' is not an integer in [1, 1024]" ${BIN} run level-1 --jobs 0)
  expect(2 "swarmform: error: step-bench: Could not convert: --robots = abc"
         ${DEV} step-bench --robots abc)
  expect(2 "swarmform: error: --steps = 100000000000000 is out of range: allowed [0, 1000000000]"
         ${DEV} step-bench --robots 10 --steps 100000000000000)
  # bench-history's date and commit are CSV fields of every later night: checked before use.
  expect(2 "swarmform: error: --date '2026-02-30': no such calendar day"
         ${DEV} bench-history night.json --csv h.csv --date 2026-02-30)
  expect(2 "swarmform: error: --date 'yesterday': expected YYYY-MM-DD"
         ${DEV} bench-history night.json --csv h.csv --date yesterday)
  expect(2 "swarmform: error: --commit 'a,b': must not hold a comma"
         ${DEV} bench-history night.json --csv h.csv --commit a,b)
  expect(2 "swarmform: error: assign: --input is required" ${DEV} assign)
  expect(2 "swarmform: error: --output 'bogus': allowed cost or assignment"
         ${DEV} assign --input ${WORK_DIR}/none.csv --output bogus)
  expect(2 "swarmform: error: run: --seed: --seed '-1' is not an integer" ${BIN} run level-1 --seed -1)
  expect(0 "Usage:" ${BIN} --help)
  expect(0 "Usage:" ${BIN} run --help)
  # Two binaries, two audiences: the researchers' --help names no developer verb, and a verb
  # that moved is answered with its new home.
  execute_process(COMMAND ${BIN} --help OUTPUT_VARIABLE help)
  foreach(verb IN ITEMS orca assign movement step-bench bench-compare bench-history science-check)
    if(help MATCHES "\n  ${verb} ")
      message(FATAL_ERROR "swarmform --help names the developer verb '${verb}':\n${help}")
    endif()
  endforeach()
  # The four study tables of earlier releases are studies now (`swarmform study NAME`).
  expect(2 "swarmform: error: unknown command 'fault-table' (it moved: run `swarmform study faults`)" ${BIN} fault-table --runs 2)
  expect(2 "swarmform: error: unknown command 'fill-table' (it moved: run `swarmform study row-filling`)" ${BIN} fill-table)
  expect(2 "swarmform: error: unknown command 'motion-table' (it moved: run `swarmform study motion`)" ${BIN} motion-table)
  expect(2 "swarmform: error: unknown command 'reorganise-table' (it moved: run `swarmform study reorganise`)" ${BIN} reorganise-table)
  expect(2 "swarmform: error: unknown command 'movement' (it moved: run `swarmform-dev step-bench`); commands: ${verbs}"
         ${BIN} movement --robots 10)
  expect(2 "swarmform: error: unknown command 'orca' (it moved: run `swarmform-dev orca`); commands: ${verbs}"
         ${BIN} orca --input x.csv)
  expect(2 "swarmform: error: no command given; commands: ${dev_verbs} (see `swarmform-dev --help`)" ${DEV})
  expect(2 "swarmform: error: unknown command 'run' (it moved: run `swarmform run`); commands: ${dev_verbs}"
         ${DEV} run level-1)
  expect(2 "swarmform: error: orca: --input is required (see `swarmform-dev orca --help`)" ${DEV} orca)
  expect(0 "Usage: swarmform-dev" ${DEV} --help)
elseif(MODE STREQUAL "version")
  expect(0 "swarmform 0.1.0 (commit " ${BIN} --version)
  if(NOT last_out MATCHES "^swarmform [0-9]+\\.[0-9]+\\.[0-9]+ \\(commit ([0-9a-f]+(-dirty)?|unknown), [A-Za-z]+ build\\)\n$")
    message(FATAL_ERROR "--version: '${last_out}'")
  endif()
elseif(MODE STREQUAL "assign_output")
  # Two instances whose optimal assignment is known by hand. File frame: place (i, j) at
  # x = (j - (n_c - 1)/2) d, y = -d i. "a": places (0,0) at (-0.5, 0), (0,1) at (0.5, 0); robot
  # 0 sits next to (0,1), robot 1 next to (0,0). "b": n_c = 1, d = 2: places (0,0) at (0,0),
  # (1,0) at (0,-2), (2,0) at (0,-4); robots at y = -4.1, 0.2, -1.9 -> rows 2, 0, 1.
  file(WRITE ${WORK_DIR}/in.csv "instance,n,n_c,d,robot,px,py\na,2,2,1,0,0.6,0\na,2,2,1,1,-0.4,0.1\nb,3,1,2,0,0,-4.1\nb,3,1,2,1,0,0.2\nb,3,1,2,2,0,-1.9\n")
  expect(0 "instance,robot,i,j\na,0,0,1\na,1,0,0\nb,0,2,0\nb,1,0,0\nb,2,1,0\n"
         ${DEV} assign --input ${WORK_DIR}/in.csv --output assignment --engine exact)
  expect(0 "instance,opt_cost\na," ${DEV} assign --input ${WORK_DIR}/in.csv --output cost)
elseif(MODE STREQUAL "step_bench_json")
  expect(0 "\"robots\": 50" ${DEV} step-bench --robots 50 --steps 30 --hash --json)
  set(json "${last_out}")
  string(JSON steps GET "${json}" steps)
  string(JSON contacts GET "${json}" contacts)
  string(JSON hash GET "${json}" state_hash)
  if(NOT steps EQUAL 30)
    message(FATAL_ERROR "step-bench --json: steps = ${steps}")
  endif()
  expect(0 "state hash           ${hash}" ${DEV} step-bench --robots 50 --steps 30 --hash)
  expect(0 "contacts             ${contacts}" ${DEV} step-bench --robots 50 --steps 30)
elseif(MODE STREQUAL "builtin_texts")
  # What users read of a built-in scenario (`list`, `show NAME`) says what a setting means, not
  # the project's history: no "issue 8" and the like.
  execute_process(COMMAND ${BIN} list RESULT_VARIABLE rc OUTPUT_VARIABLE listing)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "list: exit ${rc}")
  endif()
  string(REGEX MATCHALL "\n[a-z0-9-]+ +[-0-9.]+ +[0-9]+ +(yes|no) " lines "\n${listing}")
  set(count 0)
  set(all "${listing}")
  foreach(line IN LISTS lines)
    string(REGEX MATCH "[a-z0-9-]+" name "${line}")
    execute_process(COMMAND ${BIN} show ${name} RESULT_VARIABLE rc OUTPUT_VARIABLE text)
    if(NOT rc EQUAL 0)
      message(FATAL_ERROR "show ${name}: exit ${rc}")
    endif()
    string(APPEND all "${text}")
    math(EXPR count "${count} + 1")
    string(REGEX MATCH "[Ii]ssue #?[0-9][^\n]*" hit "${text}")
    if(hit)
      message(FATAL_ERROR "show ${name} names an issue: ${hit}")
    endif()
  endforeach()
  if(count LESS 20)
    message(FATAL_ERROR "list gave ${count} scenarios, expected at least 20:\n${listing}")
  endif()
  string(REGEX MATCH "[Ii]ssue #?[0-9][^\n]*" hit "${listing}")
  if(hit)
    message(FATAL_ERROR "list names an issue: ${hit}")
  endif()
  message("ok: list and show of ${count} scenarios name no issue")
endif()
