# Tests mirror the source folders: tests/core, tests/solvers/<solver> (assignment, dcapt, local),
# tests/experiments, tests/reports; one file per concept, named X_test.cpp after the source it
# tests. tests/cli/*.cmake add end-to-end tests of the binaries (and the tools they need);
# tests/support holds the small shared fixtures; tests/bench is the benchmark (with a CTest
# smoke run below), tests/fuzz the fuzz targets, tests/python the Python module's tests.
set(SWARMFORM_TEST_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/data)
if(SWARMFORM_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  # Each suite links only the modules it tests, so a suite builds as soon as its module does.
  set(libs_core swarmform_core SLEEF::SLEEF)  # SLEEF: test_det_math's cross-ISA check
  set(libs_solvers swarmform_assignment swarmform_local swarmform_dcapt)
  set(libs_experiments swarmform_experiments)
  set(libs_reports swarmform_reports nlohmann_json::nlohmann_json)
  foreach(suite core solvers experiments reports)
    file(GLOB_RECURSE suite_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${suite}/*.cpp)
    if(suite_sources)
      add_executable(swarmform_${suite}_tests ${suite_sources})
      target_link_libraries(swarmform_${suite}_tests PRIVATE ${libs_${suite}} swarmform_build_flags
                            GTest::gtest GTest::gtest_main TBB::tbb)
      target_compile_definitions(swarmform_${suite}_tests PRIVATE
                                 SWARMFORM_TEST_DATA_DIR="${SWARMFORM_TEST_DATA_DIR}"
                                 $<$<BOOL:${SWARMFORM_SANITIZE}>:SWARMFORM_SANITIZE_BUILD>)
      gtest_discover_tests(swarmform_${suite}_tests DISCOVERY_TIMEOUT 60
                           PROPERTIES LABELS ${suite})
    endif()
  endforeach()
  # det_math's span forms at each selectable width (the discovered tests run at the default
  # one): the same bits as the scalar calls, and the selection honoured (a width the CPU lacks
  # falls back to the default, which the test expects too).
  foreach(cap sse2 avx avx512)
    add_test(NAME DetMath.SpanFormsAtWidth.${cap}
             COMMAND swarmform_core_tests
                     --gtest_filter=DetMath.SpanFormsEqualTheScalarFormBitForBit:DetMath.WidthFollowsTheCpuUnlessSelected)
    set_tests_properties(DetMath.SpanFormsAtWidth.${cap} PROPERTIES LABELS core
                         ENVIRONMENT SWARMFORM_DET_MATH=${cap})
    # The core's rank pass (movement and sensing lists) follows the same width (eight lanes
    # with AVX-512F): the same order, ties included.
    # preferred_velocities (Eq. 2.10 over all robots) likewise: eight lanes with AVX-512F.
    add_test(NAME Drive.PreferredVelocitiesAtWidth.${cap}
             COMMAND swarmform_core_tests
                     --gtest_filter=Drive.PreferredVelocitiesEqualTheScalarCallBitForBit)
    set_tests_properties(Drive.PreferredVelocitiesAtWidth.${cap} PROPERTIES LABELS core
                         ENVIRONMENT SWARMFORM_DET_MATH=${cap})
    add_test(NAME Simulation.RankOrderAtWidth.${cap}
             COMMAND swarmform_core_tests
                     --gtest_filter=Simulation.SensingQueriesAreInExactDistanceIdOrder)
    set_tests_properties(Simulation.RankOrderAtWidth.${cap} PROPERTIES LABELS core
                         ENVIRONMENT SWARMFORM_DET_MATH=${cap})
  endforeach()
  if(NOT SWARMFORM_FUZZ)
    include(${CMAKE_CURRENT_SOURCE_DIR}/fuzz/replay.cmake)
  endif()
  file(GLOB cli_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cmake)
  foreach(f ${cli_tests})
    include(${f})
  endforeach()
  # The Python module's tests (tests/python, Debian's pytest), one CTest test per file, each
  # against the swarmform binary's own records and traces.
  if(SWARMFORM_PYTHON_FOUND)
    # test_policy compares a Python policy with the example plug-in (tests/cli/plugin.cmake).
    set(greedy_env "")
    if(TARGET greedy_nearest)
      set(greedy_env "SWARMFORM_GREEDY_PLUGIN=$<TARGET_FILE:greedy_nearest>")
    endif()
    file(GLOB python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
    foreach(f ${python_tests})
      get_filename_component(t ${f} NAME_WE)
      string(REPLACE "test_" "" t ${t})
      add_test(NAME python.${t}
               COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                       --basetemp=${CMAKE_CURRENT_BINARY_DIR}/python-${t} ${f})
      set_tests_properties(python.${t} PROPERTIES LABELS python ENVIRONMENT
        "PYTHONPATH=${PROJECT_BINARY_DIR}/python;SWARMFORM_CLI=$<TARGET_FILE:swarmform>;SWARMFORM_BUILD_DIR=${PROJECT_BINARY_DIR};CMAKE_COMMAND=${CMAKE_COMMAND};${greedy_env}")
    endforeach()
  endif()
endif()
if(SWARMFORM_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
  if(bench_sources)
    # bench_plugin.cpp compares the example policy compiled in (bench_example_policy.cpp) with
    # its plug-in build (the greedy_nearest target of tests/cli/plugin.cmake).
    add_executable(swarmform-bench ${bench_sources})
    if(TARGET greedy_nearest)
      target_compile_definitions(swarmform-bench PRIVATE
                                 SWARMFORM_BENCH_GREEDY_PLUGIN="$<TARGET_FILE:greedy_nearest>")
      add_dependencies(swarmform-bench greedy_nearest)
    endif()
    target_link_libraries(swarmform-bench PRIVATE swarmform_experiments benchmark::benchmark
                          TBB::tbb CGAL::CGAL GLPK::GLPK)
    # bench_main.cpp writes these into the JSON context (comparable results need them).
    string(TOUPPER "${CMAKE_BUILD_TYPE}" bench_config)
    target_compile_definitions(swarmform-bench PRIVATE
      SWARMFORM_BENCH_BUILD_TYPE="${CMAKE_BUILD_TYPE}"
      SWARMFORM_BENCH_COMPILER="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}"
      SWARMFORM_BENCH_CXX_FLAGS="${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${bench_config}}")
    # The commit as built, checked at every build (the header changes only with the commit).
    set(bench_commit_dir ${CMAKE_CURRENT_BINARY_DIR}/bench_commit)
    add_custom_target(swarmform_bench_commit
      COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
              -DOUT=${bench_commit_dir}/bench_commit.hpp
              -P ${CMAKE_CURRENT_SOURCE_DIR}/bench/git_commit.cmake
      BYPRODUCTS ${bench_commit_dir}/bench_commit.hpp
      COMMENT "swarmform-bench: recording the commit" VERBATIM)
    add_dependencies(swarmform-bench swarmform_bench_commit)
    target_include_directories(swarmform-bench PRIVATE ${bench_commit_dir})
    add_test(NAME cli.bench.context
             COMMAND ${CMAKE_COMMAND} -DBENCH=$<TARGET_FILE:swarmform-bench>
                     -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                     -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/cli_bench_context
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/bench/context_check.cmake)
    set_tests_properties(cli.bench.context PROPERTIES LABELS "cli" TIMEOUT 120)
    # A short smoke run of a few small benchmarks of each family (about a second): the binary
    # and its scenes build and run; timings are ci/bench's business, not this test's.
    add_test(NAME bench.smoke
             COMMAND ${CMAKE_COMMAND} -DBENCH=$<TARGET_FILE:swarmform-bench>
                     -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/bench_smoke
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/bench/smoke_check.cmake)
    set_tests_properties(bench.smoke PROPERTIES LABELS "bench" TIMEOUT 120)
  endif()
endif()
