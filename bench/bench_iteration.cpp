// One optimisation iteration of Algorithm 1 (M rollouts of N steps, the weights and the update),
// reference/ against optimized/ with 1 and all threads, reported per sample-step (M·N).
// Not a test: run by hand, ./build/bench/mppi_jump_bench; see docs/performance.md. The
// program's `mppi-jump bench` measures the same table with its own timer.
#include <benchmark/benchmark.h>
#include <omp.h>

#include "mppi_jump/engine/settings.hpp"
#include "mppi_jump/cartpole.hpp"
#include "mppi_jump/linear.hpp"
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

// A linear system (no shipped defaults) of the size of tests/crosscheck's wide one: n = 6,
// m = 5, p = 5, q = 4, B ≠ G and a rectangular H, so that its batched kernel's matrix-vector
// products are what is measured. Sampler: the quadrotor's settings with Σ_D, Σ_J resized.
LinearSystemMatrices wide_linear_matrices() {
  const int n = 6;
  LinearSystemMatrices m;
  m.A = Matrix::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    m.A(i, i) = -0.3 - 0.1 * i;
    if (i + 1 < n) m.A(i, i + 1) = 0.5;
  }
  m.B = Matrix::Zero(n, 5);
  for (int i = 0; i < 5; ++i) {
    m.B(i, i) = 1.0 + 0.1 * i;
    m.B(i + 1, i) = 0.2;
  }
  m.G = m.B * (Matrix::Identity(5, 5) + 0.1 * Matrix::Ones(5, 5));
  m.H = m.B.leftCols(4);
  m.Q = Matrix::Identity(n, n) + 0.1 * Matrix::Ones(n, n);
  m.Q_final = 2 * Matrix::Identity(n, n);
  m.x0 = Vector::LinSpaced(n, -1, 1);
  return m;
}
// The system a benchmark of S runs: S's defaults, the wide matrices for the linear system.
template <class S>
S bench_system() {
  return S();
}
template <>
LinearSystem bench_system<LinearSystem>() {
  return LinearSystem(wide_linear_matrices());
}
SamplerSettings linear_settings() {
  SamplerSettings s = quadrotor_settings();
  s.sigma_d = 0.5 * Matrix::Identity(5, 5);
  s.sigma_j = Matrix::Identity(4, 4);
  return s;
}

void report(benchmark::State& state, const SamplerSettings& s) {
  const double sample_steps = static_cast<double>(s.samples) * s.horizon;
  // kIsRate | kInvert gives seconds per sample-step; shown with an SI prefix (e.g. "412n").
  state.counters["time_per_sample_step"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * sample_steps, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

template <class S>
void reference_iteration(benchmark::State& state, SamplerSettings s) {
  const S system = bench_system<S>();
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
  const S system = bench_system<S>();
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
void BM_LinearReference(benchmark::State& st) { reference_iteration<LinearSystem>(st, linear_settings()); }
void BM_LinearOptimized(benchmark::State& st) { optimized_iteration<LinearSystem>(st, linear_settings()); }

}  // namespace

// The paper's sizes: cart pole 1000 x 100, quadrotor 3000 x 150.
BENCHMARK(BM_CartPoleReference)->Arg(1000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_QuadrotorReference)->Arg(3000)->Unit(benchmark::kMillisecond);
// Wall-clock time for the parallel versions (CPU time would add up the threads).
BENCHMARK(BM_CartPoleOptimized)->Args({1000, 1})->Args({1000, 0})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_QuadrotorOptimized)->Args({3000, 1})->Args({3000, 0})->Unit(benchmark::kMillisecond)->UseRealTime();
// The wide linear system, 3000 samples at the quadrotor's horizon.
BENCHMARK(BM_LinearReference)->Arg(3000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LinearOptimized)->Args({3000, 1})->Args({3000, 0})->Unit(benchmark::kMillisecond)->UseRealTime();
// A sweep of M for the cart pole, all threads.
BENCHMARK(BM_CartPoleOptimized)
    ->ArgsProduct({{256, 1024, 4096, 16384}, {0}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
