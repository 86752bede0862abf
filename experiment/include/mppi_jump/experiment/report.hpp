#pragma once
// The report of a finished folder: report.md, summary.json and trials.csv, with bands.csv and
// total_variance.csv where rows keep trajectories and figure1_{new,old}.csv for Fig. 1. Every
// number comes from analyze() (tests/reproduce/check_report.py recomputes them from the records).
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mppi_jump/experiment/analysis.hpp"
#include "mppi_jump/experiment/experiment_file.hpp"

namespace mppi_jump::experiment {

/// report.md's text (the build's provenance line included).
std::string report_markdown(const Experiment& e, const Analysis& a);
/// summary.json's content, without "figure1" (added once Fig. 1's trial is rerun).
nlohmann::json report_summary(const Experiment& e, const Analysis& a);

/// The sentence an "ess" calibration without an eligible candidate ends with: whose weights
/// collapse in every candidate (below e.min_ess_fraction) and where the other's reach it.
std::string calibration_collapse_sentence(const Experiment& e, const std::vector<CandidateSummary>& cal);

/// Writes the report's files into `dir` from its records `done` (key -> record).
void write_report(const Experiment& e, const std::filesystem::path& dir, const std::map<std::string, nlohmann::json>& done);

}  // namespace mppi_jump::experiment
