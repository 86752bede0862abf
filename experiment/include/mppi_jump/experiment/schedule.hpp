#pragma once
// Running an experiment into its folder: the calibration, the choice of candidate, then the
// table's trials (those of the shard), each skipped if the folder holds it already.
#include <filesystem>

#include "mppi_jump/experiment/experiment_file.hpp"
#include "mppi_jump/experiment/progress.hpp"
#include "mppi_jump/experiment/results_folder.hpp"
#include "mppi_jump/experiment/shard.hpp"

namespace mppi_jump::experiment {

/// Runs what `dir` (claimed with manifest_of(e, shard)) does not hold of the experiment and the
/// shard owns, appending each record as it finishes, then rewrites the records in canonical
/// order; returns the folder's records.
/// With `calibration_only`, stops after the calibration (its records then seed shards through
/// --calibration-from, so that n shards do not calibrate n times).
Folder run_experiment(const Experiment& e, const std::filesystem::path& dir, const Shard& shard, Progress& progress,
                      bool calibration_only = false);

/// The jobs of the experiment (of its calibration alone, with `calibration_only`) that `folder`
/// does not hold and the shard runs.
long count_jobs(const Experiment& e, const Folder& folder, const Shard& shard, bool calibration_only = false);

}  // namespace mppi_jump::experiment
