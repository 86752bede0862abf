# The installed CMake package, used from outside (examples/double_integrator).
add_test(NAME package.install_and_example
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_install.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(package.install_and_example PROPERTIES LABELS package TIMEOUT 600)
if(TARGET mppi_jump_python)  # then the installed module must be there and work
  set_tests_properties(package.install_and_example PROPERTIES
                       ENVIRONMENT "MPPI_JUMP_REQUIRE_PYTHON=1;MPPI_JUMP_PYTHON=${Python_EXECUTABLE}")
endif()
