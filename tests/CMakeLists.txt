# Test suites, one folder each, each with its CTest label:
#   unit (tests/unit), property (tests/property), statistical (tests/statistical).
# tests/support holds test-only helpers (statistics, generators); never linked into product code.
# MPPI_JUMP_STATISTICAL_TESTS=OFF leaves tests/statistical out (scripts/test.sh's sanitizer
# builds, for time: the same noise and rollout code runs there in unit, property and crosscheck).
option(MPPI_JUMP_STATISTICAL_TESTS "Build and register tests/statistical" ON)
set(_suites support unit property crosscheck reproduce package python)
if(MPPI_JUMP_STATISTICAL_TESTS)
  list(APPEND _suites statistical)
endif()
foreach(suite ${_suites})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${suite}/CMakeLists.txt)
    add_subdirectory(${suite})
  endif()
endforeach()

# The planted wiring-fault campaign (tests/mutation/wiring_faults.py, docs/testing.md §5) runs by
# hand; this checks that every fault can still be planted where the code now lives.
add_test(NAME mutation.faults_apply COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/mutation/wiring_faults.py --check)
set_tests_properties(mutation.faults_apply PROPERTIES LABELS unit)
