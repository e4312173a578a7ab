# local_sweep: the convergence sweep of the local method (issue 4). Not part of the default
# test run; build with `cmake --build <dir> --target local_sweep`.
add_executable(local_sweep local_sweep.cpp)
target_link_libraries(local_sweep PRIVATE swarmform_local CGAL::CGAL)
