#include "mppi_jump/experiment/calibration.hpp"

#include <algorithm>
#include <cmath>

#include "mppi_jump/engine/statistics.hpp"
#include "mppi_jump/experiment/records.hpp"

namespace mppi_jump::experiment {

using engine::median;
using nlohmann::json;

std::vector<std::string> calibrated_controllers() { return {"new", "old"}; }

int calibration_units(const Experiment& e) {
  return static_cast<int>(e.candidates.size() * e.calibration_rows.size());
}
int unit_candidate(const Experiment& e, int unit) { return unit / static_cast<int>(e.calibration_rows.size()); }
int unit_row(const Experiment& e, int unit) {
  return e.calibration_rows[static_cast<std::size_t>(unit) % e.calibration_rows.size()];
}

std::vector<CandidateSummary> summarize_calibration(const Experiment& e, const std::map<std::string, json>& done) {
  const int R = static_cast<int>(e.calibration_rows.size());
  std::vector<CandidateSummary> out(e.candidates.size());
  for (std::size_t k = 0; k < e.candidates.size(); ++k) {
    out[k].min_ess_fraction = 1e300;
    for (int i = 0; i < R; ++i)
      for (const auto& name : calibrated_controllers()) {
        const int unit = static_cast<int>(k) * R + i;
        std::vector<double> ess;
        int s = 0;
        for (int t = 0; t < e.calibration_trials; ++t) {
          const json& r = done.at(job_key(true, unit, name, t));
          s += r.at("success").get<bool>() && r.at("task_success").get<bool>();
          ess.push_back(number_of(r, "ess_median") / r.at("samples").get<double>());
        }
        if (i == 1) {  // matched_regime's target row
          out[k].target_successes[name] = s;
          continue;
        }
        out[k].successes[name] = s;
        out[k].ess_fraction[name] = median(ess);
        out[k].min_ess_fraction = std::min(out[k].min_ess_fraction, median(ess));
        out[k].total += s;
      }
  }
  return out;
}

MatchedRegimeCounts matched_regime_counts(const CandidateSummary& s) {
  return {s.successes.at("new"), s.successes.at("old"), s.target_successes.at("old")};
}

bool matched_regime_eligible(const MatchedRegimeCounts& c, int min_mild_successes) {
  return c.new_mild >= min_mild_successes && c.old_mild >= min_mild_successes;
}

double matched_regime_distance(const MatchedRegimeCounts& c, double target) { return std::abs(c.old_target - target); }

int choose_matched_regime(const std::vector<MatchedRegimeCounts>& counts, int min_mild_successes, double target,
                          bool* none_eligible) {
  std::vector<int> eligible;
  for (std::size_t k = 0; k < counts.size(); ++k)
    if (matched_regime_eligible(counts[k], min_mild_successes)) eligible.push_back(static_cast<int>(k));
  *none_eligible = eligible.empty();
  if (eligible.empty())
    for (std::size_t k = 0; k < counts.size(); ++k) eligible.push_back(static_cast<int>(k));
  int best = eligible[0];
  for (int k : eligible)  // strictly closer, by more than rounding: ties keep the earlier candidate
    if (matched_regime_distance(counts[k], target) < matched_regime_distance(counts[best], target) - 1e-9) best = k;
  return best;
}

double matched_regime_target(const Experiment& e) { return e.target_old_rate * e.calibration_trials; }

int choose_candidate(const Experiment& e, const std::vector<CandidateSummary>& s, bool* collapsed) {
  if (e.calibration_method == "matched_regime") {
    std::vector<MatchedRegimeCounts> counts;
    for (const CandidateSummary& c : s) counts.push_back(matched_regime_counts(c));
    return choose_matched_regime(counts, e.min_mild_successes, matched_regime_target(e), collapsed);
  }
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
