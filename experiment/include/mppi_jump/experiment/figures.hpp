#pragma once
// The figures: Fig. 1's trial rerun in full (its states, controls and noise), and drawing all
// six with scripts/figures.py from the data the reports wrote.
#include <filesystem>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "mppi_jump/experiment/analysis.hpp"
#include "mppi_jump/experiment/experiment_file.hpp"

namespace mppi_jump::experiment {

/// figure1_new.csv and figure1_old.csv: the trial analyze() chose, rerun (each trial is a pure
/// function of its key, so the rerun is that trial bit for bit; NumericalError if it is not).
void write_figure1_data(const Experiment& e, const std::filesystem::path& dir, const Analysis& a,
                        const std::map<std::string, nlohmann::json>& done);

/// Runs scripts/figures.py on the results folder `out` (its table1/ and table2/), or
/// InvalidSetting naming "figures" (the data stay; the message says how to draw them later).
void draw_figures(const std::filesystem::path& out);

}  // namespace mppi_jump::experiment
