# solvers: goal policies. assignment/ (optimal baseline, GLPK + exact engine), local/ (thesis).
swarmform_module(swarmform_assignment ${CMAKE_CURRENT_SOURCE_DIR}/assignment
                 PUBLIC swarmform_core PRIVATE GLPK::GLPK)
swarmform_module(swarmform_local ${CMAKE_CURRENT_SOURCE_DIR}/local PUBLIC swarmform_core)
