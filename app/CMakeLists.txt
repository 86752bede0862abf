# The command-line program.
add_library(mppi_jump_app STATIC config.cpp output.cpp bench.cpp statistics.cpp reproduce.cpp provenance.cpp
            build_commit.cpp)
target_include_directories(mppi_jump_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mppi_jump_app PUBLIC mppi_jump::reference mppi_jump::optimized nlohmann_json::nlohmann_json
                      Boost::headers)
# What `bench` reports as the build's flags.
string(TOUPPER "${CMAKE_BUILD_TYPE}" _build_type)
string(STRIP "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_build_type}} -ffp-contract=off" _flags)
# The commit, stamped at every build (not only when CMake configures): build_commit.hpp is
# rewritten by cmake/build_commit.cmake when `git describe` changes.
set(_commit_args -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/build_commit.hpp
                 -P ${PROJECT_SOURCE_DIR}/cmake/build_commit.cmake)
execute_process(COMMAND ${CMAKE_COMMAND} ${_commit_args})  # so that the first build has it
add_custom_target(mppi_jump_build_commit COMMAND ${CMAKE_COMMAND} ${_commit_args}
                  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/build_commit.hpp VERBATIM)
add_dependencies(mppi_jump_app mppi_jump_build_commit)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/build_info.hpp
  "#pragma once\n#define MPPI_JUMP_CXX_FLAGS \"${_flags}; kernels also -mavx2 or -mavx512f -mavx512dq, chosen at run time\"\n"
  "#define MPPI_JUMP_VERSION \"${PROJECT_VERSION}\"\n#define MPPI_JUMP_SOURCE_DIR \"${PROJECT_SOURCE_DIR}\"\n")
# The shipped experiments (experiments/*.json) compiled in, so the program carries its own.
set(_experiments "#pragma once\n")
foreach(_name table1 table2)
  set(_file ${PROJECT_SOURCE_DIR}/experiments/${_name}.json)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_file})
  file(READ ${_file} _text)
  string(APPEND _experiments "inline constexpr const char* kExperiment${_name}_raw = R\"mppijson(${_text})mppijson\";\n")
endforeach()
string(APPEND _experiments "#define kExperimentTable1 kExperimenttable1_raw\n#define kExperimentTable2 kExperimenttable2_raw\n")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/experiments.hpp "${_experiments}")
target_include_directories(mppi_jump_app PRIVATE ${CMAKE_CURRENT_BINARY_DIR})

add_executable(mppi-jump main.cpp)
target_link_libraries(mppi-jump PRIVATE mppi_jump_app mppi_jump::optimized CLI11::CLI11 Boost::headers)
install(TARGETS mppi-jump RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# reproduce draws the figures with this script: installed beside the program's share/ folder.
install(FILES ${PROJECT_SOURCE_DIR}/scripts/figures.py DESTINATION ${CMAKE_INSTALL_DATADIR}/mppi_jump)
