# swarmform_reports: aggregation (percentiles), tables (Markdown/CSV/LaTeX), SVG figures.
file(GLOB reports_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(swarmform_reports STATIC ${reports_sources})
target_include_directories(swarmform_reports PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                             PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(swarmform_reports PUBLIC swarmform_core)
