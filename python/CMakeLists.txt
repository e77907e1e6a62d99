# `import trailpatch` (issue 16): a pybind11 extension over the library, built into
# build/python/trailpatch/ beside the package's pure-Python __init__.py, so
# PYTHONPATH=build/python python3 -c "import trailpatch" works without installing.
# Debian's own python3 (not one earlier on PATH): the module must match the interpreter whose
# python3-numpy / python3-pytest the tests use.
set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python the module is built for")
find_package(Python3 3.9 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
find_package(pybind11 2.10 CONFIG REQUIRED)
# read_auto parses 36 MB outputs; simdjson's DOM is ~10x nlohmann's and Python's json.
find_package(simdjson REQUIRED)

set(TRAILPATCH_PYTHON_DIR ${PROJECT_BINARY_DIR}/python/trailpatch)
pybind11_add_module(trailpatch_python
  src/module.cc src/py_json.cc src/columns.cc src/table_columns.cc src/bind_recording.cc
  src/bind_fit.cc src/bind_pipeline.cc)
target_link_libraries(trailpatch_python PRIVATE trailpatch_sensor trailpatch_patch
                                                trailpatch_pipeline trailpatch_io trailpatch_table
                                                simdjson::simdjson)
target_compile_definitions(trailpatch_python PRIVATE TRAILPATCH_VERSION="${PROJECT_VERSION}")
set_target_properties(trailpatch_python PROPERTIES OUTPUT_NAME _trailpatch
                      LIBRARY_OUTPUT_DIRECTORY ${TRAILPATCH_PYTHON_DIR})
trailpatch_set_warnings(trailpatch_python)
# The pure-Python part of the package, copied on every build so edits show up.
add_custom_command(TARGET trailpatch_python POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/trailpatch/__init__.py
          ${TRAILPATCH_PYTHON_DIR}/__init__.py)

# cmake --install: where Debian's python3 looks for packages under the prefix
# (/usr/local/lib/python3.X/dist-packages with the default prefix /usr/local).
set(TRAILPATCH_PYTHON_INSTALL_DIR
    "lib/python3.${Python3_VERSION_MINOR}/dist-packages/trailpatch"
    CACHE STRING "Install folder of the Python package, relative to CMAKE_INSTALL_PREFIX")
install(TARGETS trailpatch_python LIBRARY DESTINATION ${TRAILPATCH_PYTHON_INSTALL_DIR})
install(FILES trailpatch/__init__.py DESTINATION ${TRAILPATCH_PYTHON_INSTALL_DIR})
