// One optimisation iteration of Algorithm 1 (M rollouts of N steps, the weights and the update),
// reference/ against optimized/ with 1 and all threads, reported per sample-step (M·N).
// Not a test: run by hand, ./build/bench/mppi_jump_bench; see docs/performance.md. The
// program's `mppi-jump bench` measures the same table with its own timer.
#include <benchmark/benchmark.h>
#include <omp.h>

#include "mppi_jump/engine/settings.hpp"
#include "mppi_jump/cartpole.hpp"
#include "mppi_jump/mpc.hpp"
#include "mppi_jump/optimized/mpc.hpp"
#include "mppi_jump/quadrotor.hpp"

using namespace mppi_jump;

namespace {

// The program's default sampler settings for each system (engine/src/settings.cpp).
SamplerSettings program_defaults(const std::string& system) {
  return engine::make_mpc_settings(engine::default_config(system), *engine::make_system(system)).sampler;
}
SamplerSettings cartpole_settings() { return program_defaults("cartpole"); }
SamplerSettings quadrotor_settings() { return program_defaults("quadrotor"); }

void report(benchmark::State& state, const SamplerSettings& s) {
  const double sample_steps = static_cast<double>(s.samples) * s.horizon;
  // kIsRate | kInvert gives seconds per sample-step; shown with an SI prefix (e.g. "412n").
  state.counters["time_per_sample_step"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * sample_steps, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

template <class S>
void reference_iteration(benchmark::State& state, SamplerSettings s) {
  const S system;
  s.samples = static_cast<int>(state.range(0));
  const reference::Sampler sampler = reference::make_sampler(system, s);
  const Vector x = system.default_initial_state();
  const ControlSequence U = system.control_init().replicate(1, s.horizon);
  std::uint64_t k = 0;
  for (auto _ : state) {
    IterationResult r = reference::optimize_control_sequence(system, sampler, UpdateLaw::importance_sampling, 1.0, x, U, k++);
    benchmark::DoNotOptimize(r.controls.data());
  }
  report(state, s);
}

// range(1): threads (0 = all).
template <class S>
void optimized_iteration(benchmark::State& state, SamplerSettings s) {
  const S system;
  s.samples = static_cast<int>(state.range(0));
  const int previous = omp_get_max_threads();
  if (state.range(1) > 0) omp_set_num_threads(static_cast<int>(state.range(1)));
  const reference::Sampler sampler = reference::make_sampler(system, s);
  const Vector x = system.default_initial_state();
  const ControlSequence U = system.control_init().replicate(1, s.horizon);
  optimized::Optimizer optimizer(system, sampler);
  std::uint64_t k = 0;
  for (auto _ : state) {
    const IterationResult& r = optimizer.iterate(UpdateLaw::importance_sampling, 1.0, x, U, k++);
    benchmark::DoNotOptimize(r.controls.data());
  }
  omp_set_num_threads(previous);
  state.SetLabel(optimized::instruction_set() + ", " + std::to_string(state.range(1) > 0 ? state.range(1) : previous) +
                 " threads");
  report(state, s);
}

void BM_CartPoleReference(benchmark::State& st) { reference_iteration<CartPole>(st, cartpole_settings()); }
void BM_QuadrotorReference(benchmark::State& st) { reference_iteration<Quadrotor>(st, quadrotor_settings()); }
void BM_CartPoleOptimized(benchmark::State& st) { optimized_iteration<CartPole>(st, cartpole_settings()); }
void BM_QuadrotorOptimized(benchmark::State& st) { optimized_iteration<Quadrotor>(st, quadrotor_settings()); }

}  // namespace

// The paper's sizes: cart pole 1000 x 100, quadrotor 3000 x 150.
BENCHMARK(BM_CartPoleReference)->Arg(1000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_QuadrotorReference)->Arg(3000)->Unit(benchmark::kMillisecond);
// Wall-clock time for the parallel versions (CPU time would add up the threads).
BENCHMARK(BM_CartPoleOptimized)->Args({1000, 1})->Args({1000, 0})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_QuadrotorOptimized)->Args({3000, 1})->Args({3000, 0})->Unit(benchmark::kMillisecond)->UseRealTime();
// A sweep of M for the cart pole, all threads.
BENCHMARK(BM_CartPoleOptimized)
    ->ArgsProduct({{256, 1024, 4096, 16384}, {0}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
