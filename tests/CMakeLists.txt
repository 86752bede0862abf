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
