#pragma once
// `mppi-jump bench`: reference/ against optimized/ (1 and all threads) at the paper's sizes,
// and a sweep of M, in one run, with the machine's description (docs/performance.md).
#include <string>

#include <nlohmann/json.hpp>

namespace mppi_jump::engine {

struct BenchOptions {
  int repetitions = 3;          // median over this many measurements
  bool quick = false;           // small sizes and short timings (for tests)
  std::string instruction_set;  // empty: the widest this CPU has
  bool progress = false;
};

nlohmann::json run_benchmarks(const BenchOptions& options);
void print_benchmarks(const nlohmann::json& report);

}  // namespace mppi_jump::engine
