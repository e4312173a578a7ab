# swarmform_core: formation space, swarm state, neighbours, ORCA, drive, physics, loop.
file(GLOB core_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(swarmform_core STATIC ${core_sources})
target_include_directories(swarmform_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                          PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(swarmform_core PUBLIC Eigen3::Eigen swarmform_build_flags PRIVATE CGAL::CGAL)
