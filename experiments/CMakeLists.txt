# swarmform_experiments: scenarios, the TBB batch runner, records. swarmform: the CLI.
file(GLOB experiments_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(swarmform_experiments STATIC ${experiments_sources})
target_include_directories(swarmform_experiments PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                                 PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(swarmform_experiments
  PUBLIC swarmform_core swarmform_assignment swarmform_local swarmform_reports
  PRIVATE TBB::tbb tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)

file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(swarmform ${cli_sources})
target_include_directories(swarmform PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cli)
target_link_libraries(swarmform PRIVATE swarmform_experiments CLI11::CLI11 TBB::tbb
                                        tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
