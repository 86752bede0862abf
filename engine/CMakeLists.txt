# The engine (mppi_jump::engine): what every front end shares. Settings (one field table), the
# system registry and defaults, trial seeding, the implementation registry, the operations
# (episode, simulate, noise streams, one update), file formats, statistics and provenance.
# Installed with the package; app/, python/, fuzz/ and bench/ link it (docs/architecture.md).
mppi_jump_add_library(engine SOURCES
  src/settings.cpp
  src/readers.cpp
  src/files.cpp
  src/statistics.cpp
  src/provenance.cpp
  src/build_commit.cpp
  src/benchmark.cpp
  src/operations.cpp
  src/records.cpp
  src/controller.cpp
)
target_link_libraries(mppi_jump_engine PUBLIC mppi_jump::reference mppi_jump::optimized nlohmann_json::nlohmann_json
                      PRIVATE $<BUILD_INTERFACE:Boost::headers>)

# What provenance reports as the build's flags.
string(TOUPPER "${CMAKE_BUILD_TYPE}" _build_type)
string(STRIP "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_build_type}} -ffp-contract=off" _flags)
# The commit, stamped at every build (not only when CMake configures): build_commit.hpp is
# rewritten by cmake/build_commit.cmake when `git describe` changes.
set(_commit_args -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/build_commit.hpp
                 -P ${PROJECT_SOURCE_DIR}/cmake/build_commit.cmake)
execute_process(COMMAND ${CMAKE_COMMAND} ${_commit_args})  # so that the first build has it
add_custom_target(mppi_jump_build_commit COMMAND ${CMAKE_COMMAND} ${_commit_args}
                  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/build_commit.hpp VERBATIM)
add_dependencies(mppi_jump_engine mppi_jump_build_commit)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/build_info.hpp
  "#pragma once\n#define MPPI_JUMP_CXX_FLAGS \"${_flags}; kernels also -mavx2 or -mavx512f -mavx512dq, chosen at run time\"\n"
  "#define MPPI_JUMP_VERSION \"${PROJECT_VERSION}\"\n#define MPPI_JUMP_SOURCE_DIR \"${PROJECT_SOURCE_DIR}\"\n")
target_include_directories(mppi_jump_engine PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
