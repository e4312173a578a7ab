# fault_table: the fault-injection measurement of experiments/README.md "Fault injection"
# (issue 9). Not part of the default build or the tests; build with
# `cmake --build --preset release --target fault_table` and run `build/release/bin/fault_table`.
add_executable(fault_table EXCLUDE_FROM_ALL fault_table.cpp)
target_link_libraries(fault_table PRIVATE swarmform_experiments swarmform_build_flags TBB::tbb)
