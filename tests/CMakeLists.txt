# Test suites, one folder each, each with its CTest label:
#   unit (tests/unit), property (tests/property), statistical (tests/statistical).
# tests/support holds test-only helpers (statistics, generators); never linked into product code.
foreach(suite support unit property statistical crosscheck reproduce package python)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${suite}/CMakeLists.txt)
    add_subdirectory(${suite})
  endif()
endforeach()
