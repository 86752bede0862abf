#include "mppi_jump/experiment/trial.hpp"

#include <vector>

#include "mppi_jump/engine/operations.hpp"
#include "mppi_jump/engine/statistics.hpp"

namespace mppi_jump::experiment {

using namespace mppi_jump::engine;
using nlohmann::json;

std::unique_ptr<System> trial_system(const Experiment& e, int candidate, const Config& config) {
  return with_task_tolerance(make_system(config), e.candidate_success.at(static_cast<std::size_t>(candidate)));
}

Trial run_trial(const Experiment& e, int candidate, const ExperimentRow& row, const ExperimentController& controller,
                int trial, std::uint64_t seed) {
  const Config c = trial_config(e, e.candidates.at(static_cast<std::size_t>(candidate)), row, controller, seed);
  const std::unique_ptr<System> system = trial_system(e, candidate, c);
  const MpcSettings settings = make_mpc_settings(c, *system, static_cast<std::uint64_t>(trial));
  const SuccessTolerances& rule = e.candidate_success.at(static_cast<std::size_t>(candidate));
  Trial t;
  // Every trial on the optimized implementation (the reference's numbers bit for bit, faster).
  t.episode = find_implementation("optimized").run_episode(*system, settings, {}, nullptr, {});
  const EpisodeResult& ep = t.episode;
  const TaskOutcome outcome = e.success_rule == "cartpole_balance"
                                  ? (ep.aborted ? TaskOutcome{false, "aborted: " + ep.abort_reason}
                                                : cartpole_balance_outcome(ep.states, c.dt, rule.balance))
                                  : quadrotor_crash_outcome(ep.states, ep.aborted);
  const EpisodeSummary summary = summarize_episode(ep);
  const bool averaged = !ep.effective_sample_sizes.empty();
  t.record = {{"controller", controller.name},
              {"trial", trial},
              {"success", outcome.success},
              {"outcome", outcome.reason},
              {"task_success", ep.outcome.success},
              {"task", ep.outcome.reason},
              {"running_cost", ep.running_cost},
              {"steps_executed", summary.steps_executed},
              {"true_jumps", summary.true_jumps},
              {"nonfinite_samples", ep.nonfinite_samples},
              // An episode aborted before its first iteration averaged nothing: ESS 0.
              {"ess_min", averaged ? ep.min_effective_sample_size : 0.0},
              {"ess_p10", averaged ? summary.p10_effective_sample_size : 0.0},
              {"ess_median", averaged ? summary.median_effective_sample_size : 0.0},
              {"ess_p90", averaged ? summary.p90_effective_sample_size : 0.0},
              {"samples", c.samples},
              {"aborted", ep.aborted},
              {"final_state", summary.final_state}};
  // R8 (an ESS band, errata E21): the temperatures the weights were adapted to, over the episode's
  // iterations; absent at the paper's fixed λ, so that every other record keeps its bytes.
  if (!ep.temperatures.empty()) {
    t.record["temperature_p10"] = quantile(ep.temperatures, 0.1);
    t.record["temperature_median"] = median(ep.temperatures);
    t.record["temperature_p90"] = quantile(ep.temperatures, 0.9);
  }
  return t;
}

}  // namespace mppi_jump::experiment
