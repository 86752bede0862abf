# A project of its own that uses an installed mppi-jump:
#   cmake -S examples/double_integrator -B build-example -DCMAKE_PREFIX_PATH=<prefix>
#   cmake --build build-example && ./build-example/double_integrator
cmake_minimum_required(VERSION 3.20)
project(double_integrator_with_jumps LANGUAGES CXX)

find_package(mppi_jump 0.2 CONFIG REQUIRED)

add_executable(double_integrator main.cpp)
# optimized brings reference with it (the same API; one target each if you want only one);
# engine reads the settings JSON the way the program does.
target_link_libraries(double_integrator PRIVATE mppi_jump::optimized mppi_jump::engine)
# The settings it reads by default (the first argument names another file).
target_compile_definitions(double_integrator PRIVATE
                           MPPI_JUMP_EXAMPLE_SETTINGS="${CMAKE_CURRENT_SOURCE_DIR}/settings.json")
# The model's batched SIMD kernels, one per instruction set, from the templated physics:
# declares damped_double_integrator_batched_kernels() (main.cpp).
mppi_jump_add_batched_model(double_integrator NAME damped_double_integrator
                            HEADER damped_double_integrator.hpp MODEL ::DampedDoubleIntegratorModel)
