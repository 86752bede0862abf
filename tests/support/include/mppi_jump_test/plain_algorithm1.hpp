#pragma once
// A plain implementation of Algorithm 1's closed loop for the tests (issue 9): the oracle that
// RunEpisode.*EqualsAPlainReplayOfAlgorithm1 (reference/) and
// OptimizedEpisode.EqualsAPlainReplayOfAlgorithm1 (optimized/) compare episodes against.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "mppi_jump/dynamics.hpp"
#include "mppi_jump/mpc.hpp"

namespace mppi_jump::test {

// A second, plain implementation of Algorithm 1's closed loop, written from the paper in the
// test and sharing nothing with run_episode_with but the primitives it calls (the iteration,
// the step noise, the Euler–Maruyama–jump step; each checked on its own elsewhere). The warm
// start, k = t·I + it, αᵏ, the controller's jump flag, the world's streams keyed (trial, 0, t)
// with its own Σ_D, ν and Σ_J, and the running cost are all restated here. Diagonal
// covariances, so that √ of the diagonal is exactly their Cholesky factor. `iterate` is the
// iteration under test (the reference's by default, optimized/'s in the cross-check).
struct PlainEpisode {
  Matrix states, controls;
  double running_cost = 0;
  std::vector<double> effective_sample_sizes;
  double min_effective_sample_size = 0;
  long long nonfinite_samples = 0;  // NaN or −inf, counted from the samples' own costs
};

inline PlainEpisode plain_algorithm1(const System& system, const MpcSettings& s,
                                     const reference::IterationFunction& iterate = reference::optimize_control_sequence) {
  SamplerSettings sampling = s.sampler;
  sampling.sample_jumps = s.controller == Controller::jump_aware;  // old MPPI never samples a jump
  const reference::Sampler sampler = reference::make_sampler(system, sampling);
  NoiseSource world;  // the true system: Σ_D (never c·Σ_D), ν, Σ_J as configured
  world.seed = s.true_noise.seed;
  world.stream = Stream::true_system;
  world.diffusion_cholesky = Matrix(s.true_noise.sigma_d.diagonal().cwiseSqrt().asDiagonal());
  world.mark_cholesky = Matrix(s.true_noise.sigma_j.diagonal().cwiseSqrt().asDiagonal());
  world.jump_probability = s.true_noise.jump_rate * s.sampler.dt;
  const double dt = s.sampler.dt;
  const int N = s.sampler.horizon, I = s.iterations_per_step;
  // R = λ Σ_D⁻¹ (these systems' noise enters through the controls: K = identity).
  const Matrix R = s.sampler.lambda * Matrix(s.sampler.sigma_d.diagonal().cwiseInverse().asDiagonal());

  PlainEpisode e;
  Vector x = system.default_initial_state();
  ControlSequence U = system.control_init().replicate(1, N);
  e.states.resize(system.state_dim(), s.steps + 1);
  e.controls.resize(system.control_dim(), s.steps);
  e.states.col(0) = x;
  for (int t = 0; t < s.steps; ++t) {
    for (int it = 0; it < I; ++it) {
      const std::uint64_t k = static_cast<std::uint64_t>(t * I + it);
      const double alpha = s.step_size.initial /
                           std::pow(1.0 + static_cast<double>(k) / s.step_size.decay_offset, s.step_size.decay_exponent);
      IterationResult r = iterate(system, sampler, s.law, alpha, x, U, k);
      U = r.controls;
      e.effective_sample_sizes.push_back(r.weights.diagnostics.effective_sample_size);
      for (const SampleRollout& sample : r.samples) {  // NaN or −inf (+inf is a legitimate weight 0)
        const double cost = s.law == UpdateLaw::importance_sampling ? sample.importance_cost : sample.state_cost;
        e.nonfinite_samples += std::isnan(cost) || cost == -std::numeric_limits<double>::infinity();
      }
    }
    const Vector u = U.col(0);
    e.running_cost += (system.state_cost(x) + 0.5 * u.dot(R * u)) * dt;
    const StepNoise noise = reference::draw_step_noise(world, s.true_noise.trial, 0, static_cast<std::uint64_t>(t));
    x = reference::euler_maruyama_jump_step(system, x, u, noise, dt, s.true_noise.jump_scaling);
    e.controls.col(t) = u;
    e.states.col(t + 1) = x;
    for (int j = 0; j + 1 < N; ++j) U.col(j) = U.col(j + 1);  // "u_i = u_{i+1}"
    U.col(N - 1) = system.control_init();                      // "u_{N-1} = u_init"
  }
  e.running_cost += system.terminal_cost(x);
  e.min_effective_sample_size =
      *std::min_element(e.effective_sample_sizes.begin(), e.effective_sample_sizes.end());
  return e;
}


}  // namespace mppi_jump::test
