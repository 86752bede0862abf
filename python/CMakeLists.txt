# The Python module mppi_jump (pybind11): python/mppi_jump/__init__.py and the compiled
# mppi_jump/_core, laid out in <build>/python so that PYTHONPATH=<build>/python imports it.
# The interpreter is Debian's /usr/bin/python3 (python3-numpy, python3-pytest) unless
# Python_EXECUTABLE says otherwise.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for")
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.10 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(STATUS "pybind11 not found (Debian pybind11-dev): the Python module is not built")
  return()
endif()
set(MPPI_JUMP_PYTHON_DIR ${CMAKE_CURRENT_BINARY_DIR} CACHE INTERNAL "")
pybind11_add_module(mppi_jump_python NO_EXTRAS module.cpp)
set_target_properties(mppi_jump_python PROPERTIES OUTPUT_NAME _core
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/mppi_jump)
target_link_libraries(mppi_jump_python PRIVATE mppi_jump::engine)
target_compile_options(mppi_jump_python PRIVATE -Wall -Wextra)
configure_file(mppi_jump/__init__.py ${CMAKE_CURRENT_BINARY_DIR}/mppi_jump/__init__.py COPYONLY)

# Installed as <prefix>/lib/python3/dist-packages/mppi_jump (Debian's layout; /usr/local's
# lib/python3.X/dist-packages is on Debian's sys.path, else set PYTHONPATH).
set(MPPI_JUMP_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
    "Where the Python package mppi_jump is installed (relative to the prefix)")
install(TARGETS mppi_jump_python LIBRARY DESTINATION ${MPPI_JUMP_PYTHON_INSTALL_DIR}/mppi_jump)
install(FILES mppi_jump/__init__.py DESTINATION ${MPPI_JUMP_PYTHON_INSTALL_DIR}/mppi_jump)
