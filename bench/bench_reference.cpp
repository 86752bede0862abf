// Cost of the reference implementation, reported per sample-step (M·N rollout steps).
#include <benchmark/benchmark.h>

#include "mppi_jump/cartpole.hpp"
#include "mppi_jump/mpc.hpp"
#include "mppi_jump/optimized/mpc.hpp"
#include "mppi_jump/quadrotor.hpp"

using namespace mppi_jump;
using namespace mppi_jump::reference;

namespace {

template <class S, bool Optimized = false>
void optimize_iteration(benchmark::State& state, SamplerSettings s) {
  const S system;
  s.samples = static_cast<int>(state.range(0));
  const Sampler sampler = make_sampler(system, s);
  const Vector x = system.default_initial_state();
  const ControlSequence U = system.control_init().replicate(1, s.horizon);
  std::uint64_t k = 0;
  for (auto _ : state) {
    IterationResult r = (Optimized ? optimized::optimize_control_sequence : reference::optimize_control_sequence)(
        system, sampler, UpdateLaw::importance_sampling, 1.0, x, U, k++);
    benchmark::DoNotOptimize(r.controls.data());
  }
  const double sample_steps = static_cast<double>(s.samples) * s.horizon;
  // kIsRate | kInvert gives seconds per sample-step; shown with an SI prefix (e.g. "412n").
  state.counters["time_per_sample_step"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * sample_steps,
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

SamplerSettings cartpole() {
  SamplerSettings s;
  s.horizon = 100;
  s.dt = 0.02;
  s.lambda = 2.0;
  s.sigma_d = Matrix::Constant(1, 1, 0.5);
  s.jump_rate = 0.25;
  s.sigma_j = Matrix::Constant(1, 1, 2.0);
  return s;
}

SamplerSettings quadrotor() {
  SamplerSettings s;
  s.horizon = 150;
  s.dt = 0.01;
  s.lambda = 4.0;
  s.sigma_d = Vector((Vector(4) << 0.04, 0.04, 0.04, 0.25).finished()).asDiagonal();
  s.jump_rate = 0.2;
  s.sigma_j = 5.0 * Matrix::Identity(4, 4);
  return s;
}

void BM_CartPoleIteration(benchmark::State& state) { optimize_iteration<CartPole>(state, cartpole()); }
void BM_QuadrotorIteration(benchmark::State& state) { optimize_iteration<Quadrotor>(state, quadrotor()); }
void BM_CartPoleIterationOptimized(benchmark::State& state) { optimize_iteration<CartPole, true>(state, cartpole()); }
void BM_QuadrotorIterationOptimized(benchmark::State& state) { optimize_iteration<Quadrotor, true>(state, quadrotor()); }

}  // namespace

BENCHMARK(BM_CartPoleIteration)->Arg(1000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_QuadrotorIteration)->Arg(300)->Unit(benchmark::kMillisecond);
// Wall-clock time for the parallel versions (CPU time would add up the threads).
BENCHMARK(BM_CartPoleIterationOptimized)->Arg(1000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_QuadrotorIterationOptimized)->Arg(300)->Unit(benchmark::kMillisecond)->UseRealTime();
