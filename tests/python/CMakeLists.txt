# The Python module against the program (tests/python/test_module.py), with pytest.
if(NOT TARGET mppi_jump_python)
  return()
endif()
add_test(NAME python.module
         COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_module.py)
set_tests_properties(python.module PROPERTIES LABELS python TIMEOUT 600
  ENVIRONMENT "PYTHONPATH=${MPPI_JUMP_PYTHON_DIR};MPPI_JUMP_BIN=$<TARGET_FILE:mppi-jump>")
# Batched Python systems (issue 20): mppi_jump.BatchedSystem and the lockstep implementation.
add_test(NAME python.batched
         COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_batched.py)
set_tests_properties(python.batched PROPERTIES LABELS python TIMEOUT 600
  ENVIRONMENT "PYTHONPATH=${MPPI_JUMP_PYTHON_DIR}")
# examples/python/pendulum.py runs (a user's numpy system in a loop of its own, both samplers).
add_test(NAME python.example_pendulum
         COMMAND ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/pendulum.py --steps 60)
set_tests_properties(python.example_pendulum PROPERTIES LABELS python TIMEOUT 300
  ENVIRONMENT "PYTHONPATH=${MPPI_JUMP_PYTHON_DIR}"
  PASS_REGULAR_EXPRESSION "new \\(jump-aware\\): (success|failure).*\nold \\(Gaussian-only\\): (success|failure)")
# The same pendulum as a mppi_jump.BatchedSystem (numpy over all samples, lockstep).
add_test(NAME python.example_pendulum_batched
         COMMAND ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/pendulum.py --steps 60 --batched)
set_tests_properties(python.example_pendulum_batched PROPERTIES LABELS python TIMEOUT 300
  ENVIRONMENT "PYTHONPATH=${MPPI_JUMP_PYTHON_DIR}"
  PASS_REGULAR_EXPRESSION "new \\(jump-aware\\): (success|failure).*\nold \\(Gaussian-only\\): (success|failure)")
# bench/python_systems.py runs (a smoke run; the numbers in docs/performance.md are a full run's).
add_test(NAME python.bench_python_systems
         COMMAND ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/bench/python_systems.py --quick)
set_tests_properties(python.bench_python_systems PROPERTIES LABELS python TIMEOUT 300
  ENVIRONMENT "PYTHONPATH=${MPPI_JUMP_PYTHON_DIR}"
  PASS_REGULAR_EXPRESSION "batched numpy +lockstep")
