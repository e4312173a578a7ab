# solvers: goal policies. assignment/ (optimal baseline, GLPK + exact engine), local/ (thesis).
file(GLOB assignment_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/assignment/src/*.cpp)
add_library(swarmform_assignment STATIC ${assignment_sources})
target_include_directories(swarmform_assignment PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/assignment/include
                                                PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/assignment/src)
target_link_libraries(swarmform_assignment PUBLIC swarmform_core PRIVATE GLPK::GLPK)

file(GLOB local_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/local/src/*.cpp)
add_library(swarmform_local STATIC ${local_sources})
target_include_directories(swarmform_local PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/local/include
                                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/local/src)
target_link_libraries(swarmform_local PUBLIC swarmform_core)
