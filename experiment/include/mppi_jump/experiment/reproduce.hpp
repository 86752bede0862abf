#pragma once
// `mppi-jump reproduce`: the experiments of Section VI (Tables I-II, Figures 1-6), each a pure
// function of (experiment file, row, controller, trial), resumable, shardable, and reported.
// Several experiment files run one after the other (a study, e.g. the multiverse), each into
// --out/<its name>, with the whole study's work and time left in the progress lines.
// The experiment files are experiments/table1.json and experiments/table2.json (compiled in).
// The parts, one a header: success_rules, experiment_file, trial, records, results_folder,
// shard, calibration, schedule, analysis, report, figures, merge.
#include <string>
#include <vector>

#include "mppi_jump/experiment/experiment_file.hpp"
#include "mppi_jump/experiment/success_rules.hpp"

namespace mppi_jump::experiment {

struct ReproduceOptions {
  std::vector<std::string> targets;  // table1 table2 figures all | merge
  std::string out = "reproduction";
  int trials = 0;                    // 0: the experiment's own
  std::string shard;                 // "i/n"
  std::vector<std::string> merge_from;
  std::vector<std::string> experiment_files;  // run these experiments (a study) instead of a shipped one
  bool draw = true;                  // run scripts/figures.py after the report
  bool calibration_only = false;     // run the calibration and stop (seed shards with it)
  std::string calibration_from;      // a folder whose complete calibration this run reuses
};

/// Runs what `options` asks for; returns the exit status. Throws InvalidSetting on bad input.
int run_reproduce(const ReproduceOptions& options);

}  // namespace mppi_jump::experiment
