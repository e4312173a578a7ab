# swarmform_experiments: scenarios, the TBB batch runner, records. swarmform: the CLI.
swarmform_module(swarmform_experiments ${CMAKE_CURRENT_SOURCE_DIR}
  PUBLIC swarmform_core swarmform_assignment swarmform_local swarmform_reports
  PRIVATE TBB::tbb tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)

file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(swarmform ${cli_sources})
target_include_directories(swarmform PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cli)
target_link_libraries(swarmform PRIVATE swarmform_experiments swarmform_build_flags CLI11::CLI11 TBB::tbb
                                        tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
