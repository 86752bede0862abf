# Benchmarks (Google Benchmark): ns per sample-step of one iteration, reference/ against
# optimized/ with 1 and all threads. Not tests: run by hand, ./build/bench/mppi_jump_bench;
# `mppi-jump bench` measures the same table; see docs/performance.md.
find_package(benchmark REQUIRED)
add_executable(mppi_jump_bench bench_iteration.cpp)
target_link_libraries(mppi_jump_bench PRIVATE mppi_jump::engine benchmark::benchmark_main)
