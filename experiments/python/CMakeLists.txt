# The Python module `swarmform` (README.md here is its manual): a pure-Python package
# (swarmform/) around one pybind11 extension, swarmform._core (src/module.cpp and its parts), which links the
# engine's own libraries. Laid out in the build tree as BUILD/python/swarmform/, so
# `PYTHONPATH=build/release/python python3 -c "import swarmform"` works without installing;
# `cmake --install` puts the same package into the prefix's Python path
# (SWARMFORM_PYTHON_INSTALL_DIR, relative to the prefix).
set(package_dir ${PROJECT_BINARY_DIR}/python/swarmform)

# pybind11 adds -flto unless the project decides; the engine's libraries are not LTO objects,
# so it buys nothing here and its serial LTRANS step prints a linker warning.
set(CMAKE_INTERPROCEDURAL_OPTIMIZATION OFF)
pybind11_add_module(swarmform_python MODULE ${CMAKE_CURRENT_SOURCE_DIR}/src/module.cpp
                    ${CMAKE_CURRENT_SOURCE_DIR}/src/python_scenarios.cpp
                    ${CMAKE_CURRENT_SOURCE_DIR}/src/python_runs.cpp
                    ${CMAKE_CURRENT_SOURCE_DIR}/src/python_policy.cpp)
set_target_properties(swarmform_python PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${package_dir})
target_link_libraries(swarmform_python PRIVATE swarmform_experiments swarmform_build_flags
                      tomlplusplus::tomlplusplus TBB::tbb)
# toml.hpp: the library's one toml++ configuration; build_info.inc: version and commit.
target_include_directories(swarmform_python PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../src
                           ${PROJECT_BINARY_DIR}/experiments/generated)

# The package's Python files, copied next to the extension (re-copied when edited).
file(GLOB python_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/swarmform/*.py)
foreach(f ${python_sources})
  get_filename_component(n ${f} NAME)
  configure_file(${f} ${package_dir}/${n} COPYONLY)
endforeach()

# Where the prefix keeps Python packages: Debian's interpreter looks in
# PREFIX/lib/python3.X/dist-packages (/usr/local/lib/... for the default prefix), others in
# site-packages.
execute_process(
  COMMAND ${Python_EXECUTABLE} -c
          "import sysconfig, os; p = sysconfig.get_path('platlib', vars={'platbase': '@', 'base': '@'}); print(os.path.relpath(p.replace('@/local/', '@/'), '@'))"
  OUTPUT_VARIABLE default_python_dir OUTPUT_STRIP_TRAILING_WHITESPACE
  RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 OR NOT default_python_dir)
  set(default_python_dir lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/site-packages)
endif()
set(SWARMFORM_PYTHON_INSTALL_DIR ${default_python_dir} CACHE STRING
    "Python package folder, relative to CMAKE_INSTALL_PREFIX")
install(TARGETS swarmform_python LIBRARY DESTINATION ${SWARMFORM_PYTHON_INSTALL_DIR}/swarmform
        COMPONENT python)
install(FILES ${python_sources} DESTINATION ${SWARMFORM_PYTHON_INSTALL_DIR}/swarmform
        COMPONENT python)
