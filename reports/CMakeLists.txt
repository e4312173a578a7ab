# swarmform_reports: aggregation (percentiles), tables (Markdown/CSV/LaTeX), SVG figures.
swarmform_module(swarmform_reports ${CMAKE_CURRENT_SOURCE_DIR} PUBLIC swarmform_core
  PRIVATE nlohmann_json::nlohmann_json)
