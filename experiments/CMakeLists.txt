# swarmform_experiments: scenarios, the TBB batch runner, records. swarmform, swarmform-dev:
# the two command-line binaries (cli/, dev/).
swarmform_module(swarmform_experiments ${CMAKE_CURRENT_SOURCE_DIR}
  PUBLIC swarmform_core swarmform_assignment swarmform_local swarmform_dcapt swarmform_reports
  PRIVATE TBB::tbb tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json ZLIB::ZLIB
  ${CMAKE_DL_LIBS})

# Built-in scenarios: experiments/scenarios/*.toml embedded as C++ raw string literals in a
# generated include (src/builtin.cpp); editing a .toml re-runs the configure step.
file(GLOB scenario_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/*.toml)
list(SORT scenario_files)
set(builtin_inc "")
foreach(f ${scenario_files})
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${f})
  file(READ ${f} content)
  get_filename_component(stem ${f} NAME_WLE)
  string(APPEND builtin_inc "{\"${stem}\", R\"swarmform_toml(${content})swarmform_toml\"},\n")
endforeach()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/generated/builtin_scenarios.inc.tmp "${builtin_inc}")
configure_file(${CMAKE_CURRENT_BINARY_DIR}/generated/builtin_scenarios.inc.tmp
               ${CMAKE_CURRENT_BINARY_DIR}/generated/builtin_scenarios.inc COPYONLY)
target_include_directories(swarmform_experiments PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)

# Studies: one file per study in studies/ (study.hpp), compiled into the library; the list of
# their definitions (study_NAME() per file studies/NAME.cpp) is generated from the folder, so
# a new study is one new file.
file(GLOB study_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/studies/*.cpp)
list(SORT study_files)
target_sources(swarmform_experiments PRIVATE ${study_files})
set(study_inc "")
foreach(f ${study_files})
  get_filename_component(stem ${f} NAME_WE)
  string(APPEND study_inc "SWARMFORM_STUDY(${stem})\n")
endforeach()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/generated/studies.inc.tmp "${study_inc}")
configure_file(${CMAKE_CURRENT_BINARY_DIR}/generated/studies.inc.tmp
               ${CMAKE_CURRENT_BINARY_DIR}/generated/studies.inc COPYONLY)

# The report page's script and style (page/), embedded like the scenarios (src/page.cpp).
set(report_inc "")
foreach(asset js css)
  set(f ${CMAKE_CURRENT_SOURCE_DIR}/page/page.${asset})
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${f})
  file(READ ${f} content)
  string(TOUPPER ${asset} upper)
  string(APPEND report_inc "inline constexpr const char* kReport${upper} = R\"swarmform_asset(${content})swarmform_asset\";\n")
endforeach()
string(REPLACE "kReportJS" "kReportJs" report_inc "${report_inc}")
string(REPLACE "kReportCSS" "kReportCss" report_inc "${report_inc}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/generated/report_assets.inc.tmp "${report_inc}")
configure_file(${CMAKE_CURRENT_BINARY_DIR}/generated/report_assets.inc.tmp
               ${CMAKE_CURRENT_BINARY_DIR}/generated/report_assets.inc COPYONLY)

# Build identity for manifest.json (src/output_folder.cpp): the git commit is baked in at
# configure time ("unknown" outside a git checkout); a "-dirty" suffix marks local edits.
set(swarmform_git_commit unknown)
find_package(Git QUIET)
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                  OUTPUT_VARIABLE _commit RESULT_VARIABLE _rc OUTPUT_STRIP_TRAILING_WHITESPACE
                  ERROR_QUIET)
  if(_rc EQUAL 0 AND _commit)
    set(swarmform_git_commit ${_commit})
    execute_process(COMMAND ${GIT_EXECUTABLE} diff --quiet HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                    RESULT_VARIABLE _dirty ERROR_QUIET)
    if(NOT _dirty EQUAL 0)
      string(APPEND swarmform_git_commit "-dirty")
    endif()
  endif()
endif()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/generated/build_info.inc.tmp
     "inline constexpr const char* kToolVersion = \"${PROJECT_VERSION}\";\n"
     "inline constexpr const char* kGitCommit = \"${swarmform_git_commit}\";\n"
     "inline constexpr const char* kBuildType = \"${CMAKE_BUILD_TYPE}\";\n")
configure_file(${CMAKE_CURRENT_BINARY_DIR}/generated/build_info.inc.tmp
               ${CMAKE_CURRENT_BINARY_DIR}/generated/build_info.inc COPYONLY)

# The two binaries share one verb registry (cli/command.cpp: the verb registry, the error format);
# each holds the verbs of its own folder's cmd_*.cpp. swarmform: the researchers' verbs
# (cli/); swarmform-dev: the oracle, benchmark and CI verbs (dev/).
add_library(swarmform_cli STATIC ${CMAKE_CURRENT_SOURCE_DIR}/cli/command.cpp)
target_include_directories(swarmform_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cli)
target_link_libraries(swarmform_cli PUBLIC swarmform_experiments CLI11::CLI11
                                     PRIVATE swarmform_build_flags)

file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/cmd_*.cpp)
add_executable(swarmform ${CMAKE_CURRENT_SOURCE_DIR}/cli/main.cpp ${cli_sources})
target_link_libraries(swarmform PRIVATE swarmform_cli swarmform_experiments swarmform_build_flags
                                        CLI11::CLI11 TBB::tbb tomlplusplus::tomlplusplus
                                        nlohmann_json::nlohmann_json)

file(GLOB dev_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dev/*.cpp)
add_executable(swarmform-dev ${dev_sources})
target_link_libraries(swarmform-dev PRIVATE swarmform_cli swarmform_experiments
                                            swarmform_build_flags CLI11::CLI11 TBB::tbb
                                            tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
