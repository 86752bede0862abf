#include "mppi_jump/engine/benchmark.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <thread>

#include "mppi_jump/optimized/mpc.hpp"
#include "mppi_jump/validation.hpp"

#include "mppi_jump/engine/operations.hpp"
#include "mppi_jump/engine/provenance.hpp"
#include "mppi_jump/engine/settings.hpp"

namespace mppi_jump::engine {

namespace {

struct Problem {
  std::string system;
  int samples, horizon;
};

// The program's default sampler settings of a system (engine/src/settings.cpp), at M x N.
SamplerSettings sampler_settings(const std::string& system, int samples, int horizon) {
  Config c = default_config(system);
  c.samples = samples;
  c.horizon = horizon;
  return make_mpc_settings(c, *make_system(system)).sampler;
}

// Seconds per call of `iteration`: the median over `repetitions` of the mean over enough
// calls to fill `min_seconds` (at least 2), after one warm-up call. Wall-clock time.
double seconds_per_iteration(const std::function<void(std::uint64_t)>& iteration, int repetitions, double min_seconds) {
  using clock = std::chrono::steady_clock;
  std::uint64_t k = 0;
  iteration(k++);
  std::vector<double> means;
  for (int r = 0; r < repetitions; ++r) {
    int calls = 0;
    const auto start = clock::now();
    double elapsed = 0;
    do {
      iteration(k++);
      ++calls;
      elapsed = std::chrono::duration<double>(clock::now() - start).count();
    } while (calls < 2 || elapsed < min_seconds);
    means.push_back(elapsed / calls);
  }
  std::sort(means.begin(), means.end());
  return means[means.size() / 2];
}

}  // namespace

nlohmann::json run_benchmarks(const BenchOptions& options) {
  if (options.repetitions < 1 || options.repetitions > 1000)
    throw InvalidSetting("repetitions", "must be in 1..1000 (got " + std::to_string(options.repetitions) + ")");
  if (!options.instruction_set.empty()) optimized::set_instruction_set(options.instruction_set);
  const int all_threads = omp_get_max_threads();
  const double min_seconds = options.quick ? 0.005 : 0.5;
  const std::vector<Problem> paper = options.quick ? std::vector<Problem>{{"cartpole", 100, 20}, {"quadrotor", 60, 15}}
                                                   : std::vector<Problem>{{"cartpole", 1000, 100}, {"quadrotor", 3000, 150}};
  const std::vector<int> sweep = options.quick ? std::vector<int>{64, 256} : std::vector<int>{256, 1024, 4096, 16384};

  nlohmann::json results = nlohmann::json::array();
  auto measure = [&](const Problem& p, const std::string& implementation, int threads, double reference_seconds) {
    const auto system = make_system(p.system);
    const reference::Sampler sampler = reference::make_sampler(*system, sampler_settings(p.system, p.samples, p.horizon));
    const Vector x = system->default_initial_state();
    const ControlSequence U = system->control_init().replicate(1, p.horizon);
    // The registry's iteration with its workspace kept (optimized/'s Optimizer, built once), as
    // a loop of one's own holds it; each call copies only the result (m x N controls, M weights).
    omp_set_num_threads(threads);
    const reference::IterationFunction iterate =
        find_implementation(implementation).iteration_with_workspace(*system, sampler);
    const double seconds = seconds_per_iteration(
        [&](std::uint64_t k) { (void)iterate(*system, sampler, UpdateLaw::importance_sampling, 1.0, x, U, k); },
        options.repetitions, min_seconds);
    omp_set_num_threads(all_threads);
    const double sample_steps = static_cast<double>(p.samples) * p.horizon;
    nlohmann::json row = {{"system", p.system},
                          {"samples", p.samples},
                          {"horizon", p.horizon},
                          {"implementation", implementation},
                          {"threads", threads},
                          {"seconds_per_iteration", seconds},
                          {"ns_per_sample_step", seconds / sample_steps * 1e9}};
    if (reference_seconds > 0) row["speedup_over_reference"] = reference_seconds / seconds;
    results.push_back(row);
    if (options.progress)
      std::fprintf(stderr, "bench: %s %dx%d %s %d thread(s): %.3f ms\n", p.system.c_str(), p.samples, p.horizon,
                   implementation.c_str(), threads, seconds * 1e3);
    return seconds;
  };
  for (const Problem& p : paper) {
    const double reference_seconds = measure(p, "reference", 1, 0);
    measure(p, "optimized", 1, reference_seconds);
    if (all_threads > 1) measure(p, "optimized", all_threads, reference_seconds);
  }
  for (int samples : sweep) measure({"cartpole", samples, options.quick ? 20 : 100}, "optimized", all_threads, 0);

  nlohmann::json machine = {{"cpu", cpu_model()},
                            {"hardware_threads", std::thread::hardware_concurrency()},
                            {"threads", all_threads},
                            {"instruction_set", optimized::instruction_set()},
                            {"vector_lanes_double", optimized::vector_lanes()},
                            {"available_instruction_sets", optimized::available_instruction_sets()},
                            {"compiler", std::string("g++ ") + __VERSION__},
                            {"flags", build_flags()}};
  return {{"machine", machine},
          {"settings", {{"repetitions", options.repetitions}, {"quick", options.quick},
                        {"statistic", "median over repetitions of the mean wall time per iteration"}}},
          {"results", results}};
}

void print_benchmarks(const nlohmann::json& report) {
  const auto& m = report["machine"];
  std::printf("mppi-jump bench: %s, %d thread(s), %s (%d doubles per vector)\n", m["cpu"].get<std::string>().c_str(),
              m["threads"].get<int>(), m["instruction_set"].get<std::string>().c_str(), m["vector_lanes_double"].get<int>());
  std::printf("  compiler %s, flags %s\n", m["compiler"].get<std::string>().c_str(), m["flags"].get<std::string>().c_str());
  std::printf("  one iteration of Algorithm 1 (M rollouts of N steps, weights, update); %s\n",
              report["settings"]["statistic"].get<std::string>().c_str());
  std::printf("  %-10s %6s %4s  %-10s %7s  %12s  %14s  %8s\n", "system", "M", "N", "kernel", "threads", "ms/iteration",
              "ns/sample-step", "speed-up");
  for (const auto& r : report["results"]) {
    char speedup[32] = "";
    if (r.contains("speedup_over_reference")) std::snprintf(speedup, sizeof speedup, "%.1fx", r["speedup_over_reference"].get<double>());
    std::printf("  %-10s %6d %4d  %-10s %7d  %12.3f  %14.2f  %8s\n", r["system"].get<std::string>().c_str(),
                r["samples"].get<int>(), r["horizon"].get<int>(), r["implementation"].get<std::string>().c_str(),
                r["threads"].get<int>(), r["seconds_per_iteration"].get<double>() * 1e3,
                r["ns_per_sample_step"].get<double>(), speedup);
  }
}

}  // namespace mppi_jump::engine
