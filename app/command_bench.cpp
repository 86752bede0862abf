// mppi-jump bench: one iteration timed, reference/ against optimized/ (1 and all threads).
#include <cstdio>
#include <memory>

#include "cli.hpp"
#include "mppi_jump/engine/benchmark.hpp"
#include "mppi_jump/engine/provenance.hpp"

namespace mppi_jump::cli {

namespace {
struct BenchFlags {
  engine::BenchOptions options;
  bool as_json = false, progress = false;
};
}  // namespace

Command add_bench_command(CLI::App& app) {
  auto f = std::make_shared<BenchFlags>();
  auto* cmd = app.add_subcommand("bench", "time one iteration: reference against optimized, 1 and all threads");
  cmd->add_flag("--json", f->as_json, "print the measurements as JSON");
  cmd->add_option("--repetitions", f->options.repetitions, "measurements per row; the median is reported (default 3)");
  cmd->add_option("--instruction-set", f->options.instruction_set,
                  "the kernels' instruction set: avx512 | avx2 | sse2 (default: the widest this CPU has)");
  cmd->add_flag("--quick", f->options.quick, "small sizes and short timings (a smoke test, not a measurement)");
  cmd->add_flag("--progress", f->progress, "print each row to stderr as it is measured");
  return {cmd, [f] {
            f->options.progress = f->progress;
            nlohmann::json report = engine::run_benchmarks(f->options);
            report["provenance"] = engine::provenance();
            if (f->as_json)
              std::printf("%s\n", report.dump(2).c_str());
            else
              engine::print_benchmarks(report);
            return 0;
          }};
}

}  // namespace mppi_jump::cli
