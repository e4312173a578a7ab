# Check script of bench.smoke (registered in tests/CMakeLists.txt): swarmform-bench runs a few
# small benchmarks of each family briefly (--benchmark_min_time=0.01, a second or so), and
# every one of them must appear in the JSON output without an error. This proves the binary
# and its scenes still build and run under CTest; it measures nothing (timings are ci/bench's).
# Run as: cmake -DBENCH=<swarmform-bench> -DWORK_DIR=<dir> -P smoke_check.cmake
cmake_policy(VERSION 3.22)
set(names BM_Orca/10 BM_NeighbourBuildQuery/grid/formation/50 BM_MovementStep/formation/50
          BM_Assign/exact/10 BM_Assign/sparse/200 BM_LocalUpdate/200)
list(JOIN names "|" alternatives)
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})
execute_process(COMMAND ${BENCH} "--benchmark_filter=^(${alternatives})$"
                        --benchmark_min_time=0.01 --benchmark_out=${WORK_DIR}/smoke.json
                        --benchmark_out_format=json
                RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "swarmform-bench: exit ${rc}\n${err}")
endif()
file(READ ${WORK_DIR}/smoke.json json)
string(JSON count ERROR_VARIABLE e LENGTH "${json}" benchmarks)
if(e)
  message(FATAL_ERROR "no benchmarks array in the JSON output: ${e}")
endif()
set(seen "")
if(count GREATER 0)
  math(EXPR last "${count} - 1")
  foreach(i RANGE ${last})
    string(JSON name GET "${json}" benchmarks ${i} name)
    string(JSON error ERROR_VARIABLE no_error GET "${json}" benchmarks ${i} error_occurred)
    if(NOT no_error AND error)
      string(JSON message ERROR_VARIABLE ignored GET "${json}" benchmarks ${i} error_message)
      message(FATAL_ERROR "${name}: error: ${message}")
    endif()
    list(APPEND seen ${name})
  endforeach()
endif()
foreach(n ${names})
  if(NOT n IN_LIST seen)
    message(FATAL_ERROR "benchmark ${n} did not run (ran: ${seen})")
  endif()
endforeach()
message(STATUS "bench.smoke: ${count} benchmarks ran: ${seen}")
