#pragma once
// Calibration: the settings the paper does not state, chosen among an experiment's candidates
// by a written rule, on seeds the reported trials never use.
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mppi_jump/experiment/experiment_file.hpp"

namespace mppi_jump::experiment {

/// The controllers every candidate is tried with: the paper's two, "new" and "old".
std::vector<std::string> calibrated_controllers();

/// A candidate's calibration trials: per controller, successes and median ESS.
struct CandidateSummary {
  std::map<std::string, int> successes;
  std::map<std::string, double> ess_fraction;  // median over trials of the per-trial median ESS / M
  double min_ess_fraction = 0;
  int total = 0;
};

/// The summaries of every candidate from the calibration records (`done`: key -> record).
std::vector<CandidateSummary> summarize_calibration(const Experiment& e, const std::map<std::string, nlohmann::json>& done);

/// The written rule (experiments/*.json "calibration.rule"): candidates whose median ESS is at
/// least min_ess_fraction of M for both controllers are eligible (all are, if none is; then
/// *collapsed); of those, the most successes of new + old on the calibration row; ties: the
/// larger ESS, then the earlier candidate.
int choose_candidate(const Experiment& e, const std::vector<CandidateSummary>& summaries, bool* collapsed);

}  // namespace mppi_jump::experiment
