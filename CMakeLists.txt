# swarmform: swarm column-formation simulator (see README.md).
cmake_minimum_required(VERSION 3.22)
project(swarmform VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# ccache (Debian ccache) when installed: a warm machine rebuilds in seconds. A fresh clone
# without it builds the same way, only slower. SWARMFORM_CCACHE=OFF turns it off.
option(SWARMFORM_CCACHE "Compile through ccache when it is installed" ON)
if(SWARMFORM_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(SWARMFORM_CCACHE_PROGRAM ccache)
  if(SWARMFORM_CCACHE_PROGRAM)
    set(CMAKE_CXX_COMPILER_LAUNCHER ${SWARMFORM_CCACHE_PROGRAM})
  endif()
endif()

option(SWARMFORM_WERROR "Treat warnings as errors" OFF)
option(SWARMFORM_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(SWARMFORM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SWARMFORM_BUILD_BENCH "Build the Google Benchmark binary" ON)
option(SWARMFORM_FUZZ "Build the libFuzzer harnesses (tests/fuzz; clang only, see ci/fuzz)" OFF)
option(SWARMFORM_PYTHON "Build the Python module swarmform when pybind11 is found (experiments/python)" ON)

# Warnings and floating-point rules live on an INTERFACE target, not global flags (STYLE.md 10).
# -ffp-contract=off: no fused multiply-add, so results do not depend on instruction selection.
# -fno-math-errno: sqrt becomes one instruction (errno is never read; results are unchanged).
add_library(swarmform_build_flags INTERFACE)
target_compile_options(swarmform_build_flags INTERFACE
  -Wall -Wextra -Wpedantic -ffp-contract=off -fno-math-errno
  $<$<BOOL:${SWARMFORM_WERROR}>:-Werror>)
if(SWARMFORM_SANITIZE)
  target_compile_options(swarmform_build_flags INTERFACE
    -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(swarmform_build_flags INTERFACE -fsanitize=address,undefined)
endif()

if(SWARMFORM_FUZZ)
  # Every library is instrumented for coverage and checked by ASan + UBSan; only the harnesses
  # link libFuzzer's main (tests/fuzz/CMakeLists.txt).
  target_compile_options(swarmform_build_flags INTERFACE
    -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer)
  target_link_options(swarmform_build_flags INTERFACE -fsanitize=address,undefined)
endif()

# The Python module (experiments/python): Debian's pybind11-dev and interpreter. Found before the
# libraries are defined because a shared module needs them compiled position-independent;
# -fno-semantic-interposition keeps the inlining of a PIE build (the same code, the same
# instruction counts). Debian's /usr/bin/python3 is preferred when present: its dist-packages
# hold python3-numpy, python3-pandas and python3-pytest (an interpreter first on PATH, e.g.
# pyenv's, does not see them); -DPython_EXECUTABLE=... picks another.
set(SWARMFORM_PYTHON_FOUND OFF)
if(SWARMFORM_PYTHON AND NOT SWARMFORM_FUZZ AND NOT SWARMFORM_SANITIZE)
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python 3.8 QUIET COMPONENTS Interpreter Development.Module)
  if(Python_FOUND)
    find_package(pybind11 2.6 CONFIG QUIET)
  endif()
  if(Python_FOUND AND pybind11_FOUND)
    set(SWARMFORM_PYTHON_FOUND ON)
    set(CMAKE_POSITION_INDEPENDENT_CODE ON)
    target_compile_options(swarmform_build_flags INTERFACE -fno-semantic-interposition)
    message(STATUS "swarmform: Python module with pybind11 ${pybind11_VERSION}, ${Python_EXECUTABLE}")
  else()
    message(STATUS "swarmform: no Python module (needs Debian pybind11-dev and python3-dev)")
  endif()
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(CGAL REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json REQUIRED)
# zlib (Debian zlib1g-dev): gzip trajectory traces (experiments/trace.hpp), the PNG reader of the
# browser test (tests/cli/report.cmake).
find_package(ZLIB REQUIRED)
find_path(GLPK_INCLUDE_DIR glpk.h REQUIRED)
find_library(GLPK_LIBRARY glpk REQUIRED)
add_library(GLPK::GLPK UNKNOWN IMPORTED)
set_target_properties(GLPK::GLPK PROPERTIES
  IMPORTED_LOCATION ${GLPK_LIBRARY} INTERFACE_INCLUDE_DIRECTORIES ${GLPK_INCLUDE_DIR})
# SLEEF (Debian libsleef-dev): the deterministic atan2/sincos behind core/det_math.hpp.
find_path(SLEEF_INCLUDE_DIR sleef.h REQUIRED)
find_library(SLEEF_LIBRARY sleef REQUIRED)
add_library(SLEEF::SLEEF UNKNOWN IMPORTED)
set_target_properties(SLEEF::SLEEF PROPERTIES
  IMPORTED_LOCATION ${SLEEF_LIBRARY} INTERFACE_INCLUDE_DIRECTORIES ${SLEEF_INCLUDE_DIR})

# swarmform_module(<target> <folder> PUBLIC <libs...> PRIVATE <libs...>): one library per
# folder, public headers in <folder>/include, sources in <folder>/src.
function(swarmform_module target folder)
  cmake_parse_arguments(M "" "" "PUBLIC;PRIVATE" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${folder}/src/*.cpp)
  if(sources)
    add_library(${target} STATIC ${sources})
    target_include_directories(${target} PUBLIC ${folder}/include PRIVATE ${folder}/src)
    target_link_libraries(${target} PUBLIC ${M_PUBLIC} swarmform_build_flags PRIVATE ${M_PRIVATE})
  else()  # a module whose sources have not landed yet: headers only
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE ${folder}/include)
    target_link_libraries(${target} INTERFACE ${M_PUBLIC} ${M_PRIVATE})
  endif()
endfunction()

add_subdirectory(core)
add_subdirectory(solvers)
add_subdirectory(reports)
add_subdirectory(experiments)
if(SWARMFORM_PYTHON_FOUND)
  add_subdirectory(experiments/python)
endif()

# The published policy interface as a header-only target (core/policy.hpp needs no library):
# what a plug-in builds against, in the tree (tests/plugins) and installed (swarmform::policy).
add_library(swarmform_policy INTERFACE)
add_library(swarmform::policy ALIAS swarmform_policy)
target_include_directories(swarmform_policy INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/core/include>
  $<INSTALL_INTERFACE:include>)
set_target_properties(swarmform_policy PROPERTIES EXPORT_NAME policy)
include(cmake/swarmformPolicy.cmake)

# `cmake --install build/release --prefix P`: the libraries, the public headers, both binaries
# and the CMake package (P/lib/cmake/swarmform: find_package(swarmform CONFIG REQUIRED)).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS swarmform_core swarmform_assignment swarmform_local swarmform_reports
                swarmform_experiments ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS swarmform swarmform-dev RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(dir core/include solvers/assignment/include solvers/local/include reports/include
            experiments/include)
  install(DIRECTORY ${dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
endforeach()
install(TARGETS swarmform_policy EXPORT swarmformTargets)
install(EXPORT swarmformTargets NAMESPACE swarmform::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/swarmform)
file(STRINGS core/include/swarmform/core/policy.hpp api_line
     REGEX "^#define SWARMFORM_POLICY_API_VERSION [0-9]+u$")
string(REGEX REPLACE ".* ([0-9]+)u$" "\\1" SWARMFORM_POLICY_API_VERSION "${api_line}")
configure_package_config_file(cmake/swarmformConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/swarmformConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/swarmform
  PATH_VARS CMAKE_INSTALL_INCLUDEDIR CMAKE_INSTALL_LIBDIR CMAKE_INSTALL_BINDIR)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/swarmformConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/swarmformConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/swarmformConfigVersion.cmake
              cmake/swarmformPolicy.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/swarmform)

if(SWARMFORM_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(SWARMFORM_BUILD_TESTS OR SWARMFORM_BUILD_BENCH)
  enable_testing()
  add_subdirectory(tests)
endif()
