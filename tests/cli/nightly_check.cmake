# Check script for the nightly-gate end-to-end tests (registered by tests/cli/nightly.cmake).
# Run as: cmake -DBIN=<swarmform> -DMODE=<mode> -DGOLDEN=<dir> -DWORK_DIR=<dir> -P nightly_check.cmake
if(NOT CMAKE_SCRIPT_MODE_FILE)
  return()  # included at configure time by tests/CMakeLists.txt: a script, not a test list
endif()
cmake_policy(VERSION 3.22)
foreach(_var BIN MODE GOLDEN WORK_DIR)
  if(NOT DEFINED ${_var})
    message(FATAL_ERROR "nightly_check.cmake: -D${_var}=... is required")
  endif()
endforeach()
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})

# Writes a Google Benchmark JSON file: two benchmarks of 9 repetitions (times with ~1 % of
# scatter), the second scaled by FACTOR_PCT / 100 (CMake has integer arithmetic only: times are
# written as integer ns), plus aggregate rows that must be ignored and a runs_per_s counter.
# MACHINE_PCT (optional, default 100) scales every benchmark, the BM_Calibration gauge included
# (a machine that is slower as a whole).
function(write_bench file cpu factor_pct)
  set(machine 100)
  if(ARGC GREATER 3)
    set(machine ${ARGV3})
  endif()
  set(noise 1000 1012 991 1005 996 1009 987 1003 998)
  set(rows "")
  foreach(bench BM_MovementStep/formation/200 BM_Assign/exact/100 BM_Calibration)
    set(scale 100)
    if(bench STREQUAL "BM_Assign/exact/100")
      set(scale ${factor_pct})
    endif()
    foreach(n ${noise})
      math(EXPR t "${n} * ${scale} * ${machine} / 10")
      math(EXPR rate "1000000000000 / ${t}")
      string(APPEND rows "{\"name\": \"${bench}\", \"run_name\": \"${bench}\", "
             "\"run_type\": \"iteration\", \"repetitions\": 9, \"iterations\": 100, "
             "\"real_time\": ${t}, \"cpu_time\": ${t}, \"time_unit\": \"ns\", "
             "\"runs_per_s\": ${rate}},\n")
    endforeach()
    string(APPEND rows "{\"name\": \"${bench}_median\", \"run_name\": \"${bench}\", "
           "\"run_type\": \"aggregate\", \"aggregate_name\": \"median\", \"real_time\": 1, "
           "\"cpu_time\": 1, \"time_unit\": \"ns\"},\n")
  endforeach()
  string(REGEX REPLACE ",\n$" "\n" rows "${rows}")
  file(WRITE ${file} "{\"context\": {\"cpu_model\": \"${cpu}\", \"git_commit\": \"abc123\"},\n"
       "\"benchmarks\": [\n${rows}]}\n")
endfunction()

# Writes a file of one benchmark, BM_Assign/exact/100, with REPS repetitions (times with ~1 %
# of scatter) scaled by FACTOR_PCT / 100.
function(write_reps file reps factor_pct)
  set(noise 1000 1012 991 1005 996 1009 987 1003 998)
  set(rows "")
  math(EXPR last "${reps} - 1")
  foreach(i RANGE ${last})
    list(GET noise ${i} n)
    math(EXPR t "${n} * ${factor_pct} * 10")
    string(APPEND rows "{\"name\": \"BM_Assign/exact/100\", \"run_name\": \"BM_Assign/exact/100\", "
           "\"run_type\": \"iteration\", \"repetitions\": ${reps}, \"iterations\": 100, "
           "\"real_time\": ${t}, \"cpu_time\": ${t}, \"time_unit\": \"ns\"},\n")
  endforeach()
  string(REGEX REPLACE ",\n$" "\n" rows "${rows}")
  file(WRITE ${file} "{\"context\": {\"cpu_model\": \"Test CPU\"},\n\"benchmarks\": [\n${rows}]}\n")
endfunction()

# Runs BIN with ARGN, checks the exit status and that the output matches every regex of EXPECT.
function(expect status)
  cmake_parse_arguments(E "" "" "ARGS;EXPECT" ${ARGN})
  execute_process(COMMAND ${BIN} ${E_ARGS} RESULT_VARIABLE rc OUTPUT_VARIABLE out
                  ERROR_VARIABLE err)
  if(NOT rc STREQUAL "${status}")
    message(FATAL_ERROR "swarmform ${E_ARGS}: exit ${rc}, expected ${status}\n${out}\n${err}")
  endif()
  foreach(re ${E_EXPECT})
    if(NOT "${out}${err}" MATCHES "${re}")
      message(FATAL_ERROR "swarmform ${E_ARGS}: output does not match '${re}':\n${out}\n${err}")
    endif()
  endforeach()
  message(STATUS "${out}${err}")
endfunction()

set(base ${WORK_DIR}/base.json)
write_bench(${base} "Test CPU" 100)
if(MODE STREQUAL "bench_identical")
  expect(0 ARGS bench-compare ${base} ${base}
         EXPECT "\\| BM_Assign/exact/100 \\| 9 \\| 9 \\| 1e\\+06 \\| 1e\\+06 \\| \\+0.00 \\| 1 \\| unchanged"
                "0 regression")
elseif(MODE STREQUAL "bench_planted")
  write_bench(${WORK_DIR}/new.json "Test CPU" 110)
  expect(1 ARGS bench-compare ${base} ${WORK_DIR}/new.json
         EXPECT "BM_Assign/exact/100 [^\n]*\\+10.00 [^\n]*\\*\\*regression\\*\\*"
                "BM_MovementStep/formation/200 [^\n]*unchanged" "1 regression")
  # Under a floor of 15 % the same slowdown passes.
  expect(0 ARGS bench-compare ${base} ${WORK_DIR}/new.json --max-slowdown 15)
elseif(MODE STREQUAL "bench_machine")
  # The whole machine 40 % slower: raw times regress everywhere, normalised by the gauge they
  # do not; a gauge shift beyond --max-machine-shift is refused.
  write_bench(${WORK_DIR}/new.json "Test CPU" 100 140)
  expect(1 ARGS bench-compare ${base} ${WORK_DIR}/new.json EXPECT "3 regression")
  expect(0 ARGS bench-compare ${base} ${WORK_DIR}/new.json --normalize BM_Calibration
              --max-machine-shift 50
         EXPECT "gauge BM_Calibration: \\+40.00 %" "in units of BM_Calibration" "0 regression")
  expect(2 ARGS bench-compare ${base} ${WORK_DIR}/new.json --normalize BM_Calibration
         EXPECT "swarmform: error: the machine-speed gauge BM_Calibration moved by 40")
  # A planted 10 % slowdown on a machine 3 % slower: found after normalisation.
  write_bench(${WORK_DIR}/slow.json "Test CPU" 110 103)
  expect(1 ARGS bench-compare ${base} ${WORK_DIR}/slow.json --normalize BM_Calibration
         EXPECT "BM_Assign/exact/100 [^\n]*\\+10.00 [^\n]*regression"
                "BM_MovementStep/formation/200 [^\n]*unchanged")
  expect(2 ARGS bench-compare ${base} ${WORK_DIR}/slow.json --normalize BM_Nope
         EXPECT "swarmform: error: the gauge benchmark BM_Nope")
elseif(MODE STREQUAL "bench_improvement")
  write_bench(${WORK_DIR}/new.json "Test CPU" 90)
  expect(0 ARGS bench-compare ${base} ${WORK_DIR}/new.json EXPECT "improvement")
elseif(MODE STREQUAL "bench_cpu_mismatch")
  write_bench(${WORK_DIR}/new.json "Other CPU" 100)
  expect(2 ARGS bench-compare ${base} ${WORK_DIR}/new.json
         EXPECT "swarmform: error: CPU models differ")
elseif(MODE STREQUAL "bench_allow_mismatch")
  write_bench(${WORK_DIR}/new.json "Other CPU" 100)
  expect(0 ARGS bench-compare ${base} ${WORK_DIR}/new.json --allow-cpu-mismatch)
elseif(MODE STREQUAL "bench_bad_json")
  file(WRITE ${WORK_DIR}/bad.json "{\"benchmarks\": [")
  expect(2 ARGS bench-compare ${base} ${WORK_DIR}/bad.json EXPECT "swarmform: error: .*bad.json")
elseif(MODE STREQUAL "bench_missing_file")
  expect(2 ARGS bench-compare ${base} ${WORK_DIR}/none.json
         EXPECT "swarmform: error: cannot read .*none.json")
elseif(MODE STREQUAL "bench_counter")
  write_bench(${WORK_DIR}/new.json "Test CPU" 110)
  expect(1 ARGS bench-compare ${base} ${WORK_DIR}/new.json --metric runs_per_s
         EXPECT "higher is better" "BM_Assign/exact/100 [^\n]*-9.09 [^\n]*regression")
  expect(2 ARGS bench-compare ${base} ${WORK_DIR}/new.json --metric no_such_counter
         EXPECT "swarmform: error: .*no benchmark reports no_such_counter")
elseif(MODE STREQUAL "bench_exact")
  # ci/bench-instructions' format: one repetition, an `instructions` count per row.
  function(write_counts file count)
    file(WRITE ${file} "{\"context\": {\"cpu_model\": \"Test CPU\"}, \"benchmarks\": [\n"
         "{\"name\": \"IR_MovementStep/formation/200\", \"run_name\": "
         "\"IR_MovementStep/formation/200\", \"run_type\": \"iteration\", \"real_time\": 9, "
         "\"cpu_time\": 9, \"time_unit\": \"s\", \"instructions\": ${count}}]}\n")
  endfunction()
  write_counts(${WORK_DIR}/ir-base.json 3110)
  write_counts(${WORK_DIR}/ir-same.json 3110)
  write_counts(${WORK_DIR}/ir-slow.json 3421)  # a planted 10 % more instructions
  set(gate --metric instructions --exact --max-slowdown 1)
  expect(0 ARGS bench-compare ${WORK_DIR}/ir-base.json ${WORK_DIR}/ir-same.json ${gate}
         EXPECT "an exact count" "formation/200 [^\n]*unchanged")
  expect(1 ARGS bench-compare ${WORK_DIR}/ir-base.json ${WORK_DIR}/ir-slow.json ${gate}
         EXPECT "formation/200 [^\n]*\\+10.00 [^\n]*regression")
  # Without --exact one repetition per side can never be significant: the reason for the flag,
  # and a refusal rather than a silent "unchanged".
  expect(2 ARGS bench-compare ${WORK_DIR}/ir-base.json ${WORK_DIR}/ir-slow.json
         --metric instructions EXPECT "more repetitions are needed")
elseif(MODE STREQUAL "bench_underpowered")
  # Issue 37: +50 % with 3 against 5 repetitions. The smallest p a U test gives 3 and 5 values
  # is 2 / C(8, 3) = 0.036 > 0.01: the gate must refuse (it said "unchanged", exit 0), naming
  # the count that can reach alpha (5 and 5: 2 / C(10, 5) = 0.0079).
  write_reps(${WORK_DIR}/b3.json 3 100)
  write_reps(${WORK_DIR}/n5.json 5 150)
  expect(2 ARGS bench-compare ${WORK_DIR}/b3.json ${WORK_DIR}/n5.json
         EXPECT "swarmform: error: BM_Assign/exact/100: 3 and 5 repetitions cannot reach p < 0.01"
                "0.036" "more repetitions are needed: at least 5 in each file")
  # At alpha = 0.05 the same files can be tested (2 / 56 = 0.036 < 0.05), with compare.py's
  # warning below 9 repetitions; +50 % is then a regression.
  expect(1 ARGS bench-compare ${WORK_DIR}/b3.json ${WORK_DIR}/n5.json --alpha 0.05
         EXPECT "swarmform: warning: .*3 and 5 repetitions; results unreliable, 9\\+ repetitions"
                "\\+50.00 [^\n]*regression")
  # One repetition at +10 % (was "unchanged", exit 0).
  write_reps(${WORK_DIR}/b1.json 1 100)
  write_reps(${WORK_DIR}/n1.json 1 110)
  expect(2 ARGS bench-compare ${WORK_DIR}/b1.json ${WORK_DIR}/n1.json
         EXPECT "1 and 1 repetitions cannot reach")
elseif(MODE STREQUAL "bench_aggregates_only")
  # --benchmark_report_aggregates_only: no repetition rows (was "only in base", exit 0).
  file(WRITE ${WORK_DIR}/agg.json "{\"context\": {\"cpu_model\": \"Test CPU\"}, \"benchmarks\": [\n"
       "{\"name\": \"BM_Assign/exact/100_mean\", \"run_name\": \"BM_Assign/exact/100\", "
       "\"run_type\": \"aggregate\", \"aggregate_name\": \"mean\", \"repetitions\": 9, "
       "\"real_time\": 5, \"cpu_time\": 5, \"time_unit\": \"ns\"}]}\n")
  expect(2 ARGS bench-compare ${base} ${WORK_DIR}/agg.json
         EXPECT "swarmform: error: .*agg.json: 1 benchmark\\(s\\), e.g. BM_Assign/exact/100, have only aggregate rows"
                "benchmark_report_aggregates_only")
elseif(MODE STREQUAL "bench_bad_values")
  # Negative and wrongly typed fields: exit 2 naming the file (the type error was a raw
  # nlohmann exception without the file).
  file(READ ${base} text)
  string(REPLACE "\"cpu_time\": 1000" "\"cpu_time\": -1000" neg "${text}")
  file(WRITE ${WORK_DIR}/neg.json "${neg}")
  expect(2 ARGS bench-compare ${base} ${WORK_DIR}/neg.json
         EXPECT "swarmform: error: .*neg.json: benchmark row [0-9]+ .*cpu_time = -1e\\+06, expected a finite time >= 0")
  string(REPLACE "\"time_unit\": \"ns\"" "\"time_unit\": 7" typed "${text}")
  file(WRITE ${WORK_DIR}/typed.json "${typed}")
  expect(2 ARGS bench-compare ${base} ${WORK_DIR}/typed.json
         EXPECT "swarmform: error: .*typed.json: benchmark row 1: \"time_unit\" is not a string")
  string(REPLACE "\"cpu_time\": 1000" "\"cpu_time\": 1e999" big "${text}")
  file(WRITE ${WORK_DIR}/big.json "${big}")
  expect(2 ARGS bench-compare ${base} ${WORK_DIR}/big.json EXPECT "swarmform: error: .*big.json")
elseif(MODE STREQUAL "bench_dev_zero")
  # An endless input fails fast with the limit named (both readers read until bad_alloc).
  if(EXISTS /dev/zero)
    string(TIMESTAMP t0 "%s")
    expect(2 ARGS bench-compare ${base} /dev/zero
           EXPECT "swarmform: error: /dev/zero: larger than 64 MiB")
    expect(2 ARGS bench-history /dev/zero --csv ${WORK_DIR}/h.csv
           EXPECT "swarmform: error: /dev/zero: larger than 64 MiB")
    string(TIMESTAMP t1 "%s")
    math(EXPR took "${t1} - ${t0}")
    if(took GREATER 20)
      message(FATAL_ERROR "reading /dev/zero took ${took} s")
    endif()
  endif()
elseif(MODE STREQUAL "science_identical")
  expect(0 ARGS science-check --golden ${GOLDEN} --only level-2 --jobs 2
         EXPECT "11 golden records; 0 differ" "identical")
elseif(MODE STREQUAL "science_planted")
  # A planted change of one rule constant (V_s, Eq. 2.4): the level-2 cell moves. 1.05, not
  # 1.1: with the engine profile's ORCA nonagon 1.1 shifts level 2 by +8 % only (p = 0.14).
  expect(1 ARGS science-check --golden ${GOLDEN} --only level-2 --jobs 2
                --set local.vision_short_d=1.05
         EXPECT "3.1 level-2 local t_c \\| 10 \\|[^\n]*\\*\\*moved\\*\\*" "cells moved significantly: fail")
elseif(MODE STREQUAL "science_no_golden")
  expect(2 ARGS science-check --golden ${WORK_DIR}/none --only level-2
         EXPECT "swarmform: error: .*runs.jsonl does not exist")
elseif(MODE STREQUAL "history")
  expect(0 ARGS bench-history ${base} --csv ${WORK_DIR}/h/bench.csv --date 2026-01-01)
  write_bench(${WORK_DIR}/new.json "Test CPU" 110)
  expect(0 ARGS bench-history ${WORK_DIR}/new.json --csv ${WORK_DIR}/h/bench.csv
                --date 2026-01-02 --svg ${WORK_DIR}/h/trend.svg)
  file(READ ${WORK_DIR}/h/bench.csv csv)
  if(NOT csv MATCHES "^date,commit,benchmark,median_cpu_time_ns\n2026-01-01,abc123,BM_MovementStep/formation/200,1000000\n2026-01-01,abc123,BM_Assign/exact/100,1000000\n2026-01-01,abc123,BM_Calibration,1000000\n2026-01-02,abc123,BM_MovementStep/formation/200,1000000\n2026-01-02,abc123,BM_Assign/exact/100,1100000\n2026-01-02,abc123,BM_Calibration,1000000\n$")
    message(FATAL_ERROR "unexpected history CSV:\n${csv}")
  endif()
  file(READ ${WORK_DIR}/h/trend.svg svg)
  if(NOT svg MATCHES "last 2 nights" OR NOT svg MATCHES "<polyline" OR NOT svg MATCHES "BM_Assign/exact/100")
    message(FATAL_ERROR "unexpected trend SVG:\n${svg}")
  endif()
else()
  message(FATAL_ERROR "nightly_check.cmake: unknown MODE ${MODE}")
endif()
