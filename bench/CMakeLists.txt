# Benchmarks (Google Benchmark): ns per sample-step of the reference rollouts and updates.
# Not tests: run by hand, ./build/bench/mppi_jump_bench; see docs/performance.md.
find_package(benchmark REQUIRED)
add_executable(mppi_jump_bench bench_reference.cpp)
target_link_libraries(mppi_jump_bench PRIVATE mppi_jump::optimized benchmark::benchmark_main)
