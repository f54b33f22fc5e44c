# The Python package `malha`: malha/__init__.py and the compiled malha/_malha module, assembled
# in BUILD/python (tests put that on PYTHONPATH) and installed into
# P/lib/python3/dist-packages/malha (Debian's layout; or set MALHA_PYTHON_INSTALL_DIR).
# Python3 and pybind11 are found by the top-level CMakeLists.txt (Debian's interpreter first).
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG REQUIRED)
pybind11_add_module(malha_python MODULE malha_python.cpp)
set_target_properties(malha_python PROPERTIES OUTPUT_NAME _malha
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python/malha)
target_link_libraries(malha_python PRIVATE Malha::io Malha::solver $<BUILD_INTERFACE:malha_warnings>)
configure_file(malha/__init__.py ${PROJECT_BINARY_DIR}/python/malha/__init__.py COPYONLY)
set(MALHA_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING "Where the Python package is installed (under the prefix)")
install(TARGETS malha_python LIBRARY DESTINATION ${MALHA_PYTHON_INSTALL_DIR}/malha)
install(FILES malha/__init__.py DESTINATION ${MALHA_PYTHON_INSTALL_DIR}/malha)
if(BUILD_SHARED_LIBS)
  set_target_properties(malha_python PROPERTIES INSTALL_RPATH "$ORIGIN/../../../../${CMAKE_INSTALL_LIBDIR}")
endif()
