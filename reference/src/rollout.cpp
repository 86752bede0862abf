#include "mppi_jump/rollout.hpp"

#include <cmath>
#include <cstdio>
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
  require_finite("cross_term", s.cross_term_coefficient);
  if (!(s.cross_term_coefficient >= 0.0 && s.cross_term_coefficient <= 1.0)) {
    char text[80];
    std::snprintf(text, sizeof text, "must be in [0, 1] (got %.17g)", s.cross_term_coefficient);
    throw InvalidSetting("cross_term", text);
  }
  // R8's band (errata E21): off (high = 0), or 0 < low < high <= 1.
  require_finite("ess_band_low", s.ess_band.low);
  require_finite("ess_band_high", s.ess_band.high);
  if (!(s.ess_band.low == 0.0 && s.ess_band.high == 0.0)) {
    char text[160];
    if (!(s.ess_band.low > 0.0 && s.ess_band.low < 1.0)) {
      std::snprintf(text, sizeof text, "must be in (0, 1) and below ess_band_high, or 0 with it (off) (got %.17g)",
                    s.ess_band.low);
      throw InvalidSetting("ess_band_low", text);
    }
    if (!(s.ess_band.high > s.ess_band.low && s.ess_band.high <= 1.0)) {
      std::snprintf(text, sizeof text, "must be in (ess_band_low, 1] = (%.17g, 1], or 0 with it (off) (got %.17g)",
                    s.ess_band.low, s.ess_band.high);
      throw InvalidSetting("ess_band_high", text);
    }
  }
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
  if (s.world_jump_law && s.sample_jumps) {  // Eq. (12)'s γ^J, γ^M (errata E20)
    require_covariance("sigma_j", s.world_jump_law->sigma_j, system.jump_dim(), /*allow_semidefinite=*/true);
    sampler.jump_ratio = jump_likelihood_ratio({s.jump_rate, s.sigma_j}, *s.world_jump_law, s.dt);
  }
  return sampler;
}

SampleRollout start_rollout(const System& system, int N, const Vector& x0) {
  SampleRollout r;
  r.states.resize(system.state_dim(), N + 1);
  r.noise.resize(system.diffusion_dim(), N);
  r.perturbation.resize(system.control_dim(), N);
  r.jumps.assign(N, 0);
  r.marks.resize(system.jump_dim(), N);
  r.states.col(0) = x0;
  return r;
}

void end_diverged_rollout(SampleRollout& r, int i) {
  // Reported, never averaged; the rest of the record is NaN too (x_i itself stays recorded).
  const Eigen::Index N = r.noise.cols();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  r.states.rightCols(N - i).setConstant(nan);
  r.noise.rightCols(N - i).setConstant(nan);
  r.perturbation.rightCols(N - i).setConstant(nan);
  r.marks.rightCols(N - i).setConstant(nan);
  r.state_cost = r.importance_cost = nan;
}

// Algorithm 1's body of "for i", the sums of Eq. (34) with q̃ of Eq. (35)
void record_step(SampleRollout& r, const Sampler& sampler, int i, const Vector& u, const StepNoise& noise,
                 const NoiseChannels& channels, const ImportanceMetric& metric, double q_x) {
  const SamplerSettings& s = sampler.settings;
  const ImportanceParameters parameters{s.lambda, s.exploration, s.dt, s.cross_term_coefficient};
  // Errata E13: Algorithm 1 puts the jump into the likelihood terms; Section III does not.
  const Vector eta = s.importance_noise == ImportanceNoise::combined
                         ? combined_noise(channels, noise, s.dt, s.jump_scaling)
                         : noise.diffusion;
  r.state_cost += q_x * s.dt;
  r.importance_cost += importance_sampled_step_cost(q_x, u, eta, metric, sampler.sigma_d_inverse,
                                                    parameters) * s.dt;
  if (noise.jump && sampler.jump_ratio.active)  // Eq. (12)'s γ^J γ^M (errata E20)
    r.importance_cost += jump_likelihood_cost(sampler.jump_ratio, noise.mark, s.lambda);
  r.noise.col(i) = eta;
  r.perturbation.col(i) = control_perturbation(metric, eta, s.dt);
  r.jumps[i] = noise.jump;
  r.marks.col(i) = noise.mark;
}

void add_terminal_cost(SampleRollout& r, double phi) {
  r.state_cost += phi;
  r.importance_cost += phi;
}

// Algorithm 1, "for i = 0 to N − 1" for one sample m, with S̃ as in Eq. (34)
SampleRollout sample_rollout(const System& system, const Sampler& sampler, const Vector& x0,
                             const ControlSequence& controls, std::uint64_t iteration,
                             std::uint64_t sample) {
  const SamplerSettings& s = sampler.settings;
  const int N = s.horizon;

  SampleRollout r = start_rollout(system, N, x0);
  Vector x = x0;
  // K, J and 𝒢, ℬ at x_j (errata E5); computed once when they do not depend on the state.
  const bool constant = system.noise_channels_constant();
  NoiseChannels channels = system.noise_channels(x);
  ImportanceMetric metric = importance_metric(channels.control, sampler.sigma_d_inverse);
  for (int i = 0; i < N; ++i) {
    if (!x.allFinite()) {
      end_diverged_rollout(r, i);
      return r;
    }
    const StepNoise noise = draw_step_noise(sampler.noise, iteration, sample, i);
    if (!constant && i > 0) {
      channels = system.noise_channels(x);
      metric = importance_metric(channels.control, sampler.sigma_d_inverse);
    }
    const Vector u = controls.col(i);
    record_step(r, sampler, i, u, noise, channels, metric, system.state_cost(x));
    x = euler_maruyama_jump_step(system, x, u, noise, s.dt, s.jump_scaling);
    r.states.col(i + 1) = x;
  }
  add_terminal_cost(r, system.terminal_cost(x));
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
