#include "mppi_jump/engine/records.hpp"

#include <vector>

#include "mppi_jump/engine/settings.hpp"

namespace mppi_jump::engine {

nlohmann::json episode_record(const System& system, const std::string& controller, const std::string& law,
                              const EpisodeResult& e) {
  const EpisodeSummary s = summarize_episode(e);
  return {{"system", system.name()},
          {"controller", controller},
          {"law", law},
          {"success", e.outcome.success},
          {"outcome", e.outcome.reason},
          {"steps_executed", s.steps_executed},
          {"final_state", s.final_state},
          {"running_cost", e.running_cost},
          {"true_jumps", s.true_jumps},
          {"nonfinite_samples", e.nonfinite_samples},
          {"min_effective_sample_size", e.min_effective_sample_size},
          {"median_effective_sample_size", s.median_effective_sample_size},
          {"aborted", e.aborted}};
}

nlohmann::json matrix_json(const Matrix& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
    rows.push_back(row);
  }
  return rows;
}

nlohmann::json update_trace(const Config& c, const System& system, std::uint64_t iteration, const UpdateOutcome& u) {
  const IterationResult& r = u.result;
  const auto& d = r.weights.diagnostics;
  nlohmann::json samples = nlohmann::json::array();
  for (std::size_t m = 0; m < r.samples.size(); ++m) {
    const SampleRollout& s = r.samples[m];
    samples.push_back({{"sample", m},
                       {"state_cost", s.state_cost},
                       {"importance_cost", s.importance_cost},
                       {"weight", r.weights.weights[static_cast<Eigen::Index>(m)]},
                       {"jumps", std::vector<int>(s.jumps.begin(), s.jumps.end())},
                       {"noise", matrix_json(s.noise.transpose())},
                       {"marks", matrix_json(s.marks.transpose())},
                       {"perturbation", matrix_json(s.perturbation.transpose())}});
  }
  const Vector& x = u.initial_state;
  return {{"settings", to_json(c)},
          {"iteration", iteration},
          {"initial_state", std::vector<double>(x.data(), x.data() + x.size())},
          {"controls_before", matrix_json(u.controls_before.transpose())},
          {"controls_after", matrix_json(r.controls.transpose())},
          {"diagnostics", {{"nonfinite_costs", d.nonfinite_costs}, {"infinite_costs", d.infinite_costs},
                           {"min_cost", d.min_cost}, {"effective_sample_size", d.effective_sample_size},
                           {"free_energy_estimate", free_energy_estimate(c, system, r)}}},
          {"samples", samples}};
}

}  // namespace mppi_jump::engine
