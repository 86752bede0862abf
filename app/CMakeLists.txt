# The command-line program.
add_library(mppi_jump_app STATIC config.cpp output.cpp bench.cpp statistics.cpp)
target_include_directories(mppi_jump_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mppi_jump_app PUBLIC mppi_jump::reference mppi_jump::optimized nlohmann_json::nlohmann_json
                      Boost::headers)
# What `bench` reports as the build's flags.
string(TOUPPER "${CMAKE_BUILD_TYPE}" _build_type)
string(STRIP "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_build_type}} -ffp-contract=off" _flags)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/build_info.hpp
  "#pragma once\n#define MPPI_JUMP_CXX_FLAGS \"${_flags}; kernels also -mavx2 or -mavx512f -mavx512dq, chosen at run time\"\n")
target_include_directories(mppi_jump_app PRIVATE ${CMAKE_CURRENT_BINARY_DIR})

add_executable(mppi-jump main.cpp)
target_link_libraries(mppi-jump PRIVATE mppi_jump_app mppi_jump::optimized CLI11::CLI11 Boost::headers)
