#include "mppi_jump/engine/operations.hpp"

#include <cmath>
#include <limits>
#include <memory>

#include "mppi_jump/engine/files.hpp"
#include "mppi_jump/engine/records.hpp"
#include "mppi_jump/engine/statistics.hpp"
#include "mppi_jump/lockstep.hpp"
#include "mppi_jump/optimized/mpc.hpp"
#include "mppi_jump/noise.hpp"
#include "mppi_jump/rollout.hpp"
#include "mppi_jump/update.hpp"
#include "mppi_jump/validation.hpp"

namespace mppi_jump::engine {

namespace {
// Function pointers to the overloads with every argument (the headers give defaults).
EpisodeResult reference_episode(const System& s, const MpcSettings& m, const ProgressCallback& p,
                                const EpisodeCheckpoint* r, const CheckpointCallback& c) {
  return reference::run_episode(s, m, p, r, c);
}
EpisodeResult optimized_episode(const System& s, const MpcSettings& m, const ProgressCallback& p,
                                const EpisodeCheckpoint* r, const CheckpointCallback& c) {
  return optimized::run_episode(s, m, p, r, c);
}
reference::IterationFunction reference_iteration(const System&, const reference::Sampler&) {
  return reference::optimize_control_sequence;  // no workspace to keep
}
EpisodeResult lockstep_episode(const System& s, const MpcSettings& m, const ProgressCallback& p,
                               const EpisodeCheckpoint* r, const CheckpointCallback& c) {
  return lockstep::run_episode(s, m, p, r, c);
}
reference::IterationFunction lockstep_iteration(const System&, const reference::Sampler&) {
  return lockstep::optimize_control_sequence;  // no workspace to keep
}
reference::IterationFunction optimized_iteration(const System& system, const reference::Sampler& sampler) {
  auto optimizer = std::make_shared<optimized::Optimizer>(system, sampler);
  return [optimizer](const System&, const reference::Sampler&, UpdateLaw law, double step_size, const Vector& x,
                     const ControlSequence& controls, std::uint64_t k) {
    return optimizer->iterate(law, step_size, x, controls, k);
  };
}
}  // namespace

const std::vector<Implementation>& implementations() {
  static const std::vector<Implementation> registry = {
      {"reference", "serial, one function per equation (reference/)", reference_episode,
       reference::optimize_control_sequence, reference::sample_rollouts, reference_iteration},
      {"optimized", "batched SIMD kernels, OpenMP threads (optimized/)", optimized_episode,
       optimized::optimize_control_sequence, optimized::sample_rollouts, optimized_iteration},
      // Step i of every sample together: one call per step of a batched system's functions (a
      // numpy system from Python); any other System through per-sample calls (serial).
      {"lockstep", "serial, all samples stepped together: one batched call per step (mppi_jump/lockstep.hpp)",
       lockstep_episode, lockstep::optimize_control_sequence, lockstep::sample_rollouts, lockstep_iteration},
  };
  return registry;
}

const Implementation& find_implementation(const std::string& name) {
  for (const Implementation& i : implementations())
    if (name == i.name) return i;
  std::string names;
  const std::vector<Implementation>& all = implementations();
  for (std::size_t k = 0; k < all.size(); ++k)
    names += std::string(k == 0 ? "" : k + 1 == all.size() ? " or " : ", ") + all[k].name;
  throw InvalidSetting("implementation", "must be " + names + " (got " + quote_input(name) + ")");
}

EpisodeSummary summarize_episode(const EpisodeResult& e) {
  EpisodeSummary s;
  for (char j : e.true_jumps) s.true_jumps += j;
  s.steps_executed = e.controls.cols();
  const Vector last = e.states.col(e.states.cols() - 1);
  s.final_state.assign(last.data(), last.data() + last.size());
  s.median_effective_sample_size = median(e.effective_sample_sizes);
  s.p10_effective_sample_size = quantile(e.effective_sample_sizes, 0.1);
  s.p90_effective_sample_size = quantile(e.effective_sample_sizes, 0.9);
  return s;
}

UpdateOutcome one_update(const Config& c, const MpcSettings& settings, const System& system,
                         const Implementation& implementation, const ControlSequence* controls,
                         std::uint64_t iteration) {
  UpdateOutcome out;
  out.controls_before = controls ? *controls : ControlSequence(system.control_init().replicate(1, c.horizon));
  out.initial_state = start_state(settings, system);
  const reference::Sampler sampler = controller_sampler(settings, system);
  out.result = implementation.optimize_control_sequence(system, sampler, settings.law,
                                                        settings.step_size.at(static_cast<long long>(iteration)),
                                                        out.initial_state, out.controls_before, iteration);
  return out;
}

void require_compare_trials(int trials) {
  if (trials < 1 || trials > 1000000)
    throw InvalidSetting("trials", "must be in 1..1000000 (got " + std::to_string(trials) + ")");
}

CompareOutcome compare_controllers(const Config& base, const System& system, const Implementation& implementation,
                                  int trials, nlohmann::json finished,
                                  const std::function<void(const nlohmann::json&)>& saved,
                                  const std::function<ProgressCallback(int, const std::string&)>& progress,
                                  bool keep_episodes) {
  require_compare_trials(trials);
  CompareOutcome out;
  out.trials = trials;
  out.records = std::move(finished);
  for (int trial = 0; trial < trials; ++trial) {
    for (const std::string controller : {"new", "old"}) {
      if (find_compare_trial(out.records, trial, controller)) continue;
      Config c = base;
      c.controller = controller;
      const MpcSettings settings = make_mpc_settings(c, system, static_cast<std::uint64_t>(trial));
      EpisodeResult e = implementation.run_episode(system, settings, progress ? progress(trial, controller) : nullptr,
                                                   nullptr, {});
      out.aborted_any |= e.aborted;
      nlohmann::json record = episode_record(system, c.controller, c.law, e);
      record["trial"] = trial;
      out.records.push_back(record);
      if (keep_episodes) out.episodes.push_back(std::move(e));
      if (saved) saved(out.records);
    }
  }
  // Paired comparison over trials 0..trials−1.
  const PairedSummary summary = paired_summary(out.records, trials);
  out.success_new = summary.success_new;
  out.success_old = summary.success_old;
  out.only_new = summary.only_new;
  out.only_old = summary.only_old;
  out.mean_cost_new = summary.mean_cost_new;
  out.mean_cost_old = summary.mean_cost_old;
  out.mcnemar_p = mcnemar_p_value(out.only_new, out.only_old);
  out.wilson_new = wilson_interval(out.success_new, trials);
  out.wilson_old = wilson_interval(out.success_old, trials);
  return out;
}

void for_each_draw(const NoiseStream& stream, std::uint64_t iteration,
                   const std::function<void(int, int, const StepNoise&)>& visit) {
  for (int m = 0; m < stream.samples; ++m)
    for (int i = 0; i < stream.steps; ++i)
      visit(m, i, reference::draw_step_noise(stream.source, iteration, static_cast<std::uint64_t>(m),
                                             static_cast<std::uint64_t>(i)));
}

double free_energy_estimate(const Config& c, const System& system, const IterationResult& result) {
  Vector importance_costs(static_cast<Eigen::Index>(result.samples.size()));
  for (std::size_t m = 0; m < result.samples.size(); ++m)
    importance_costs[static_cast<Eigen::Index>(m)] = result.samples[m].importance_cost;
  return reference::importance_sampled_free_energy(importance_costs, c.lambda, c.exploration, c.horizon,
                                                   system.diffusion_dim());
}

EpisodeResult simulate_open_loop(const Config& c, const System& system, const ControlSequence& controls,
                                 bool noise) {
  Config with_horizon = c;
  if (c.horizon < 1) with_horizon.horizon = 1;  // the horizon is not used; its check must pass
  const MpcSettings settings = make_mpc_settings(with_horizon, system);
  TrueNoiseSettings world = settings.true_noise;
  if (!noise) {
    world.sigma_d.setZero();
    world.jump_rate = 0;
  }
  const NoiseSource source = reference::true_noise_source(system, world, c.dt);
  EpisodeResult e;
  const Eigen::Index T = controls.cols();
  e.states.resize(system.state_dim(), T + 1);
  e.controls = controls;
  e.true_diffusion.resize(system.diffusion_dim(), T);
  e.true_marks.resize(system.jump_dim(), T);
  e.true_jumps.assign(static_cast<std::size_t>(T), 0);
  Vector x = start_state(settings, system);
  e.states.col(0) = x;
  for (Eigen::Index t = 0; t < T; ++t) {
    reference::TrueStep step = reference::true_system_step(system, source, world, x, controls.col(t), t, c.dt);
    x = std::move(step.next);
    e.states.col(t + 1) = x;
    e.true_diffusion.col(t) = step.noise.diffusion;
    e.true_jumps[static_cast<std::size_t>(t)] = step.noise.jump;
    e.true_marks.col(t) = step.noise.mark;
  }
  return e;
}

}  // namespace mppi_jump::engine
