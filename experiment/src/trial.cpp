#include "mppi_jump/experiment/trial.hpp"

#include <vector>

#include "mppi_jump/engine/statistics.hpp"
#include "mppi_jump/optimized/mpc.hpp"

namespace mppi_jump::experiment {

using namespace mppi_jump::engine;
using nlohmann::json;

Trial run_trial(const Experiment& e, const System& system, const json& candidate, const ExperimentRow& row,
                const ExperimentController& controller, int trial, std::uint64_t seed) {
  const Config c = trial_config(e, candidate, row, controller, seed);
  const MpcSettings settings = make_mpc_settings(c, system, static_cast<std::uint64_t>(trial));
  Trial t;
  t.episode = optimized::run_episode(system, settings);
  const EpisodeResult& ep = t.episode;
  const TaskOutcome outcome = e.success_rule == "cartpole_balance"
                                  ? (ep.aborted ? TaskOutcome{false, "aborted: " + ep.abort_reason}
                                                : cartpole_balance_outcome(ep.states, c.dt, e.balance))
                                  : quadrotor_crash_outcome(ep.states, ep.aborted);
  int jumps = 0;
  for (char j : ep.true_jumps) jumps += j;
  const Vector last = ep.states.col(ep.states.cols() - 1);
  t.record = {{"controller", controller.name},
              {"trial", trial},
              {"success", outcome.success},
              {"outcome", outcome.reason},
              {"task_success", ep.outcome.success},
              {"task", ep.outcome.reason},
              {"running_cost", ep.running_cost},
              {"steps_executed", ep.controls.cols()},
              {"true_jumps", jumps},
              {"nonfinite_samples", ep.nonfinite_samples},
              // An episode aborted before its first iteration averaged nothing: ESS 0.
              {"ess_min", ep.effective_sample_sizes.empty() ? 0.0 : ep.min_effective_sample_size},
              {"ess_p10", ep.effective_sample_sizes.empty() ? 0.0 : quantile(ep.effective_sample_sizes, 0.1)},
              {"ess_median", ep.effective_sample_sizes.empty() ? 0.0 : median(ep.effective_sample_sizes)},
              {"ess_p90", ep.effective_sample_sizes.empty() ? 0.0 : quantile(ep.effective_sample_sizes, 0.9)},
              {"samples", c.samples},
              {"aborted", ep.aborted},
              {"final_state", std::vector<double>(last.data(), last.data() + last.size())}};
  return t;
}

}  // namespace mppi_jump::experiment
