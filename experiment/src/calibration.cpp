#include "mppi_jump/experiment/calibration.hpp"

#include <algorithm>

#include "mppi_jump/engine/statistics.hpp"
#include "mppi_jump/experiment/records.hpp"

namespace mppi_jump::experiment {

using engine::median;
using nlohmann::json;

std::vector<std::string> calibrated_controllers() { return {"new", "old"}; }

std::vector<CandidateSummary> summarize_calibration(const Experiment& e, const std::map<std::string, json>& done) {
  std::vector<CandidateSummary> out(e.candidates.size());
  for (std::size_t k = 0; k < e.candidates.size(); ++k) {
    out[k].min_ess_fraction = 1e300;
    for (const auto& name : calibrated_controllers()) {
      std::vector<double> ess;
      int s = 0;
      for (int t = 0; t < e.calibration_trials; ++t) {
        const json& r = done.at(job_key(true, static_cast<int>(k), name, t));
        s += r.at("success").get<bool>() && r.at("task_success").get<bool>();
        ess.push_back(number_of(r, "ess_median") / r.at("samples").get<double>());
      }
      out[k].successes[name] = s;
      out[k].ess_fraction[name] = median(ess);
      out[k].min_ess_fraction = std::min(out[k].min_ess_fraction, median(ess));
      out[k].total += s;
    }
  }
  return out;
}

int choose_candidate(const Experiment& e, const std::vector<CandidateSummary>& s, bool* collapsed) {
  std::vector<int> eligible;
  for (std::size_t k = 0; k < s.size(); ++k)
    if (s[k].min_ess_fraction >= e.min_ess_fraction) eligible.push_back(static_cast<int>(k));
  *collapsed = eligible.empty();
  if (eligible.empty())
    for (std::size_t k = 0; k < s.size(); ++k) eligible.push_back(static_cast<int>(k));
  int best = eligible[0];
  for (int k : eligible)
    if (s[k].total > s[best].total || (s[k].total == s[best].total && s[k].min_ess_fraction > s[best].min_ess_fraction))
      best = k;
  return best;
}

}  // namespace mppi_jump::experiment
