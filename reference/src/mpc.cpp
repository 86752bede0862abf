#include "mppi_jump/mpc.hpp"

#include <algorithm>
#include <cmath>

#include "mppi_jump/dynamics.hpp"
#include "mppi_jump/validation.hpp"

namespace mppi_jump::reference {

// Algorithm 1: "u_i = u_{i+1}" for i = 0..N−2, then "u_{N−1} = u_init"
ControlSequence shift_control_sequence(const ControlSequence& controls, const Vector& u_init) {
  ControlSequence shifted(controls.rows(), controls.cols());
  const Eigen::Index N = controls.cols();
  if (N > 1) shifted.leftCols(N - 1) = controls.rightCols(N - 1);
  shifted.col(N - 1) = u_init;
  return shifted;
}

ControlSequence clamp_controls(const ControlSequence& controls, const Vector& lower,
                               const Vector& upper) {
  ControlSequence clamped = controls;
  for (Eigen::Index j = 0; j < controls.cols(); ++j)
    clamped.col(j) = controls.col(j).cwiseMax(lower).cwiseMin(upper);
  return clamped;
}

double law_cost(const SampleRollout& sample, UpdateLaw law) {
  return law == UpdateLaw::importance_sampling ? sample.importance_cost : sample.state_cost;
}

// Algorithm 1: the update loop
IterationResult update_from_rollouts(const System& system, const Sampler& sampler, UpdateLaw law,
                                     double step_size, const ControlSequence& controls,
                                     std::vector<SampleRollout> samples) {
  IterationResult result;
  result.samples = std::move(samples);
  const std::size_t M = result.samples.size();
  Vector costs(static_cast<Eigen::Index>(M));
  std::vector<ControlSequence> perturbations;
  perturbations.reserve(M);
  for (std::size_t m = 0; m < M; ++m) {
    const SampleRollout& r = result.samples[m];
    costs[static_cast<Eigen::Index>(m)] = law_cost(r, law);
    perturbations.push_back(r.perturbation);
  }
  // Eq. (37) at λ, or at R8's adapted temperature (errata E21).
  if (sampler.settings.ess_band.active())
    adapted_temperature(costs, sampler.settings.lambda, sampler.settings.ess_band, result.weights);
  else
    result.weights = importance_weights(costs, sampler.settings.lambda);
  const ControlSequence updated =
      law == UpdateLaw::importance_sampling
          ? importance_sampling_update(controls, perturbations, result.weights.weights)
          : stochastic_gradient_update(controls, perturbations, result.weights.weights, step_size);
  result.controls = clamp_controls(updated, system.control_lower(), system.control_upper());
  return result;
}

// Algorithm 1: the sampling loop and the update loop, once
IterationResult optimize_control_sequence(const System& system, const Sampler& sampler,
                                          UpdateLaw law, double step_size, const Vector& x,
                                          const ControlSequence& controls, std::uint64_t k) {
  return update_from_rollouts(system, sampler, law, step_size, controls,
                              sample_rollouts(system, sampler, x, controls, k));
}

NoiseSource true_noise_source(const System& system, const TrueNoiseSettings& s, double dt) {
  require_covariance("true_sigma_d", s.sigma_d, system.diffusion_dim(), /*allow_semidefinite=*/true);
  require_covariance("true_sigma_j", s.sigma_j, system.jump_dim(), /*allow_semidefinite=*/true);
  NoiseSource source;
  source.seed = s.seed;
  source.stream = Stream::true_system;
  source.diffusion_cholesky = covariance_cholesky(s.sigma_d);
  source.mark_cholesky = covariance_cholesky(s.sigma_j);
  source.jump_probability = jump_probability(s.jump_rate, dt);
  return source;
}

namespace {
// What validate() checks beyond the sampler and the true system's noise (run_episode_with makes
// those itself, which checks them: so an episode builds each once).
void validate_loop(const System& system, const MpcSettings& s) {
  if (s.steps < 1) throw InvalidSetting("steps", "must be >= 1 (got " + std::to_string(s.steps) + ")");
  if (s.iterations_per_step < 1)
    throw InvalidSetting("iterations", "must be >= 1 (got " + std::to_string(s.iterations_per_step) + ")");
  require_positive("alpha", s.step_size.initial);
  require_nonnegative("alpha_decay", s.step_size.decay_exponent);
  require_positive("alpha_offset", s.step_size.decay_offset);
  if (s.initial_state.size() != 0) {
    if (s.initial_state.size() != system.state_dim())
      throw InvalidSetting("initial_state", "must have " + std::to_string(system.state_dim()) +
                                                " components (got " +
                                                std::to_string(s.initial_state.size()) + ")");
    require_finite("initial_state", s.initial_state);
  }
  if (s.initial_controls.size() != 0) {
    if (s.initial_controls.rows() != system.control_dim() ||
        s.initial_controls.cols() != s.sampler.horizon)
      throw InvalidSetting("initial_controls", "must be " + std::to_string(system.control_dim()) +
                                                   " x horizon (" + std::to_string(s.sampler.horizon) + ")");
    require_finite("initial_controls", s.initial_controls);
  }
}
}  // namespace

void validate(const System& system, const MpcSettings& s) {
  (void)make_sampler(system, s.sampler);
  (void)true_noise_source(system, s.true_noise, s.sampler.dt);
  validate_loop(system, s);
}

EpisodeResult run_episode(const System& system, const MpcSettings& settings,
                          const ProgressCallback& progress, const EpisodeCheckpoint* resume,
                          const CheckpointCallback& checkpoint) {
  return run_episode_with(optimize_control_sequence, system, settings, progress, resume, checkpoint);
}

// Algorithm 1: "execute u_0" — the world's noise is keyed (trial, 0, t): its own stream per trial.
TrueStep true_system_step(const System& system, const NoiseSource& world, const TrueNoiseSettings& settings,
                          const Vector& x, const Vector& u, std::int64_t t, double dt) {
  TrueStep step;
  step.noise = draw_step_noise(world, settings.trial, 0, static_cast<std::uint64_t>(t));
  step.next = euler_maruyama_jump_step(system, x, u, step.noise, dt, settings.jump_scaling);
  return step;
}

// Algorithm 1: "while task not completed"
EpisodeResult run_episode_with(const IterationFunction& iterate, const System& system,
                               const MpcSettings& settings, const ProgressCallback& progress,
                               const EpisodeCheckpoint* resume, const CheckpointCallback& checkpoint) {
  // validate(), in its order, building the sampler and the world once.
  SamplerSettings sampler_settings = settings.sampler;
  sampler_settings.sample_jumps = settings.controller == Controller::jump_aware;
  const Sampler sampler = make_sampler(system, sampler_settings);
  const NoiseSource world = true_noise_source(system, settings.true_noise, sampler_settings.dt);
  validate_loop(system, settings);
  const double dt = sampler_settings.dt;
  const int T = settings.steps;
  const Eigen::Index n = system.state_dim(), m = system.control_dim();

  Vector x = settings.initial_state.size() ? settings.initial_state : system.default_initial_state();
  ControlSequence U = settings.initial_controls.size()
                          ? settings.initial_controls
                          : ControlSequence(system.control_init().replicate(1, sampler_settings.horizon));

  EpisodeResult e;
  e.states.resize(n, T + 1);
  e.controls.resize(m, T);
  e.true_diffusion.resize(system.diffusion_dim(), T);
  e.true_marks.resize(system.jump_dim(), T);
  e.true_jumps.assign(T, 0);
  e.states.col(0) = x;
  e.min_effective_sample_size = sampler_settings.samples;
  e.effective_sample_sizes.reserve(static_cast<std::size_t>(T) * settings.iterations_per_step);
  const bool adapted = sampler_settings.ess_band.active();  // R8: λ' is recorded per iteration
  const Matrix R = control_cost_matrix(
      importance_metric(system.noise_channels(x).control, sampler.sigma_d_inverse).metric,
      sampler_settings.lambda);

  int executed = 0;
  if (resume) {
    const EpisodeResult& r = resume->so_far;
    if (resume->next_step < 0 || resume->next_step > T || r.states.rows() != n ||
        r.states.cols() != T + 1 || r.controls.cols() != T || r.true_diffusion.cols() != T ||
        r.true_marks.cols() != T || static_cast<int>(r.true_jumps.size()) != T ||
        resume->controls.rows() != m || resume->controls.cols() != sampler_settings.horizon ||
        r.effective_sample_sizes.size() !=
            static_cast<std::size_t>(resume->next_step) * static_cast<std::size_t>(settings.iterations_per_step) ||
        r.temperatures.size() != (adapted ? r.effective_sample_sizes.size() : 0))
      throw InvalidSetting("checkpoint", "does not fit these settings (steps, horizon or system)");
    e = r;
    U = resume->controls;
    executed = resume->next_step;
    x = e.states.col(executed);
  }
  for (int t = executed; t < T; ++t) {
    for (int it = 0; it < settings.iterations_per_step; ++it) {
      const std::uint64_t k = static_cast<std::uint64_t>(t) * settings.iterations_per_step + it;
      try {
        IterationResult r =
            iterate(system, sampler, settings.law, settings.step_size.at(static_cast<long long>(k)), x, U, k);
        U = std::move(r.controls);
        e.nonfinite_samples += r.weights.diagnostics.nonfinite_costs;
        e.min_effective_sample_size =
            std::min(e.min_effective_sample_size, r.weights.diagnostics.effective_sample_size);
        e.effective_sample_sizes.push_back(r.weights.diagnostics.effective_sample_size);
        if (adapted) e.temperatures.push_back(r.weights.diagnostics.temperature);
      } catch (const NumericalError& error) {
        e.aborted = true;
        e.abort_reason = "step " + std::to_string(t) + ": " + error.what();
        break;
      }
    }
    if (e.aborted) break;
    // "Execute control policy u_0" on the true system, driven by its own noise.
    const Vector u0 = U.col(0);
    e.running_cost += (system.state_cost(x) + 0.5 * u0.dot(R * u0)) * dt;
    TrueStep step = true_system_step(system, world, settings.true_noise, x, u0, t, dt);
    const StepNoise& noise = step.noise;
    x = std::move(step.next);
    e.controls.col(t) = u0;
    e.true_diffusion.col(t) = noise.diffusion;
    e.true_jumps[t] = noise.jump;
    e.true_marks.col(t) = noise.mark;
    e.states.col(t + 1) = x;
    executed = t + 1;
    if (!x.allFinite()) {
      e.aborted = true;
      e.abort_reason = "the true state became non-finite at step " + std::to_string(t);
      break;
    }
    U = shift_control_sequence(U, system.control_init());
    if (progress) progress(t + 1, T, x);
    if (checkpoint) checkpoint(EpisodeCheckpoint{t + 1, U, e});
  }
  e.states.conservativeResize(n, executed + 1);
  e.controls.conservativeResize(m, executed);
  e.true_diffusion.conservativeResize(Eigen::NoChange, executed);
  e.true_marks.conservativeResize(Eigen::NoChange, executed);
  e.true_jumps.resize(executed);
  if (x.allFinite()) e.running_cost += system.terminal_cost(x);
  e.outcome = e.aborted ? TaskOutcome{false, "aborted: " + e.abort_reason}
                        : system.evaluate_task(e.states, dt);
  return e;
}

}  // namespace mppi_jump::reference
