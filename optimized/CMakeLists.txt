# optimized/: the reference API with parallel rollouts (OpenMP), bit-identical results.
find_package(OpenMP REQUIRED)
add_library(mppi_jump_optimized src/mpc.cpp)
add_library(mppi_jump::optimized ALIAS mppi_jump_optimized)
target_include_directories(mppi_jump_optimized PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(mppi_jump_optimized PUBLIC mppi_jump::reference OpenMP::OpenMP_CXX)
target_compile_options(mppi_jump_optimized PRIVATE -Wall -Wextra -Wpedantic)
