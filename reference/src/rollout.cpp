#include "mppi_jump/rollout.hpp"

#include <cmath>
#include <limits>

#include "mppi_jump/dynamics.hpp"
#include "mppi_jump/validation.hpp"

namespace mppi_jump::reference {

Sampler make_sampler(const System& system, const SamplerSettings& s) {
  if (s.samples < 1) throw InvalidSetting("samples", "must be >= 1 (got " + std::to_string(s.samples) + ")");
  if (s.horizon < 1) throw InvalidSetting("horizon", "must be >= 1 (got " + std::to_string(s.horizon) + ")");
  require_positive("dt", s.dt);
  require_positive("lambda", s.lambda);
  require_positive("exploration", s.exploration);
  require_covariance("sigma_d", s.sigma_d, system.diffusion_dim());
  require_covariance("sigma_j", s.sigma_j, system.jump_dim(), /*allow_semidefinite=*/true);
  Sampler sampler;
  sampler.settings = s;
  sampler.noise.seed = s.seed;
  sampler.noise.stream = Stream::sampling;
  sampler.noise.diffusion_cholesky = covariance_cholesky(s.exploration * s.sigma_d);
  sampler.noise.mark_cholesky = covariance_cholesky(s.sigma_j);
  const double p = jump_probability(s.jump_rate, s.dt);  // validates ν Δt < 1
  sampler.noise.jump_probability = s.sample_jumps ? p : 0.0;
  sampler.sigma_d_inverse = s.sigma_d.llt().solve(Matrix::Identity(s.sigma_d.rows(), s.sigma_d.cols()));
  return sampler;
}

// Algorithm 1, "for i = 0 to N − 1" for one sample m, with S̃ as in Eq. (34)
SampleRollout sample_rollout(const System& system, const Sampler& sampler, const Vector& x0,
                             const ControlSequence& controls, std::uint64_t iteration,
                             std::uint64_t sample) {
  const SamplerSettings& s = sampler.settings;
  const Eigen::Index n = system.state_dim(), m = system.control_dim();
  const Eigen::Index p = system.diffusion_dim(), q = system.jump_dim();
  const int N = s.horizon;
  const ImportanceParameters parameters{s.lambda, s.exploration, s.dt};

  SampleRollout r;
  r.states.resize(n, N + 1);
  r.noise.resize(p, N);
  r.perturbation.resize(m, N);
  r.jumps.assign(N, 0);
  r.marks.resize(q, N);
  r.states.col(0) = x0;
  Vector x = x0;
  // K, J and 𝒢, ℬ at x_j (errata E5); computed once when they do not depend on the state.
  const bool constant = system.noise_channels_constant();
  NoiseChannels channels = system.noise_channels(x);
  ImportanceMetric metric = importance_metric(channels.control, sampler.sigma_d_inverse);
  for (int i = 0; i < N; ++i) {
    if (!x.allFinite()) {
      // A diverged rollout: its costs are NaN, so importance_weights gives it weight 0 and
      // counts it (reported, never averaged); the rest of its record is NaN too.
      const double nan = std::numeric_limits<double>::quiet_NaN();
      r.states.rightCols(N - i).setConstant(nan);
      r.noise.rightCols(N - i).setConstant(nan);
      r.perturbation.rightCols(N - i).setConstant(nan);
      r.marks.rightCols(N - i).setConstant(nan);
      r.state_cost = r.importance_cost = nan;
      return r;
    }
    const StepNoise noise = draw_step_noise(sampler.noise, iteration, sample, i);
    if (!constant && i > 0) {
      channels = system.noise_channels(x);
      metric = importance_metric(channels.control, sampler.sigma_d_inverse);
    }
    const Vector u = controls.col(i);
    // Errata E13: Algorithm 1 puts the jump into the likelihood terms; Section III does not.
    const Vector eta = s.importance_noise == ImportanceNoise::combined
                           ? combined_noise(channels, noise, s.dt, s.jump_scaling)
                           : noise.diffusion;
    const double q_x = system.state_cost(x);
    r.state_cost += q_x * s.dt;
    r.importance_cost += importance_sampled_step_cost(q_x, u, eta, metric, sampler.sigma_d_inverse,
                                                      parameters) * s.dt;
    r.noise.col(i) = eta;
    r.perturbation.col(i) = control_perturbation(metric, eta, s.dt);
    r.jumps[i] = noise.jump;
    r.marks.col(i) = noise.mark;
    x = euler_maruyama_jump_step(system, x, u, noise, s.dt, s.jump_scaling);
    r.states.col(i + 1) = x;
  }
  const double phi = system.terminal_cost(x);
  r.state_cost += phi;
  r.importance_cost += phi;
  return r;
}

std::vector<SampleRollout> sample_rollouts(const System& system, const Sampler& sampler,
                                           const Vector& x0, const ControlSequence& controls,
                                           std::uint64_t iteration) {
  std::vector<SampleRollout> rollouts;
  rollouts.reserve(sampler.settings.samples);
  for (int m = 0; m < sampler.settings.samples; ++m)
    rollouts.push_back(sample_rollout(system, sampler, x0, controls, iteration, m));
  return rollouts;
}

}  // namespace mppi_jump::reference
