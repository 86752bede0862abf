#include "mppi_jump/experiment/schedule.hpp"

#include <omp.h>

#include <chrono>
#include <string>

#include "mppi_jump/engine/provenance.hpp"
#include "mppi_jump/experiment/calibration.hpp"
#include "mppi_jump/experiment/records.hpp"
#include "mppi_jump/experiment/trial.hpp"

namespace mppi_jump::experiment {

using namespace mppi_jump::engine;

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Runs every job of `phase` that the folder does not hold and the shard owns.
void run_jobs(const Experiment& e, Folder& folder, bool calibration, int chosen, const Shard& shard,
              Progress& progress) {
  const auto system = make_system(e.system);  // its state names, for the kept trajectories
  const auto [rows, trials, names] = phase_of(e, calibration);
  const fs::path file = folder.dir / (calibration ? "calibration.jsonl" : "trials.jsonl");
  fs::path timing = folder.dir / "timing.jsonl";
  // Trial-major: every row gets trial t before any row gets trial t + 1, so an interrupted run
  // holds a complete prefix of trials (a report with --trials t is possible at any time).
  for (int t = 0; t < trials; ++t) {
    for (int r = 0; r < rows; ++r) {
      // Calibration: r is a unit (candidate, calibration row); calibration_units().
      const ExperimentRow& row = calibration ? e.rows[unit_row(e, r)] : e.rows[r];
      const int k = calibration ? unit_candidate(e, r) : chosen;
      const json& candidate = e.candidates[k];
      // Calibration runs whole in every shard (it is small, and every shard needs its choice).
      if (!calibration && !owned(shard, r, t, rows)) continue;
      for (const auto& name : names) {
        const std::string key = job_key(calibration, r, name, t);
        const bool wants_trajectory = !calibration && row.trajectories;
        if (folder.done.count(key) && (!wants_trajectory || fs::exists(folder.dir / trajectory_name(r, name, t)))) {
          continue;
        }
        const auto start = std::chrono::steady_clock::now();
        Trial trial = run_trial(e, k, row, controller_named(e, name), t, calibration ? e.calibration_seed : e.seed);
        json record = {{"key", key}, {"phase", calibration ? "calibration" : "table"}, {"row", r}};
        // matched_regime's units name their candidate and row, so that an outside check
        // (tests/reproduce/check_report.py) re-derives the choice from the records alone. The
        // ess method's records are those of before (their unit is the candidate).
        if (calibration && e.calibration_method == "matched_regime")
          record.update({{"candidate", k}, {"calibration_row", unit_row(e, r)}});
        record.update(trial.record);
        if (wants_trajectory) {
          const double dt = trial_config(e, candidate, row, controller_named(e, name), e.seed).dt;
          write_trajectory(folder.dir / trajectory_name(r, name, t), *system, trial.episode.states, dt,
                           e.trajectory_stride);
        }
        if (!folder.done.count(key)) append_record(file, record);
        folder.done[key] = record;
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        append_record(timing, {{"key", key}, {"seconds", seconds}, {"threads", omp_get_max_threads()},
                               {"commit", build_commit()}});
        progress.tick();
      }
    }
    if (!progress.tty && progress.ran > 0)
      progress.line("[" + e.name + "] " + (calibration ? "calibration" : "table") + ": trial " + std::to_string(t + 1) +
                    "/" + std::to_string(trials) + " done in every " + (calibration ? "candidate" : "row") + " (" +
                    progress.counts() + ")");
  }
}

}  // namespace

long count_jobs(const Experiment& e, const Folder& f, const Shard& shard, bool calibration_only) {
  long n = 0;
  for (int u = 0; u < calibration_units(e); ++u)
    for (int t = 0; t < e.calibration_trials; ++t)
      for (const auto& name : calibrated_controllers()) n += !f.done.count(job_key(true, u, name, t));
  if (calibration_only) return n;
  // A table job runs when its record is missing, or when its row keeps trajectories and the
  // trajectory is missing (run_jobs reruns the episode to write it).
  for (int r = 0; r < static_cast<int>(e.rows.size()); ++r)
    for (int t = 0; t < e.trials; ++t)
      if (owned(shard, r, t, static_cast<int>(e.rows.size())))
        for (const auto& c : e.controllers)
          n += !f.done.count(job_key(false, r, c.name, t)) ||
               (e.rows[r].trajectories && !fs::exists(f.dir / trajectory_name(r, c.name, t)));
  return n;
}

Folder run_experiment(const Experiment& e, const fs::path& dir, const Shard& shard, Progress& progress,
                      bool calibration_only) {
  Folder folder = load_folder(dir, true);
  progress.restart(e.name, count_jobs(e, folder, shard, calibration_only));
  if (progress.total == 0) progress.line("[" + e.name + "] all trials already in " + dir.string());
  run_jobs(e, folder, true, 0, shard, progress);
  bool collapsed = false;
  const int chosen = choose_candidate(e, summarize_calibration(e, folder.done), &collapsed);
  const char* none_eligible = e.calibration_method == "matched_regime"
                                  ? " (no candidate eligible: chosen among all)"
                                  : " (no candidate eligible: some controller's weights collapse in each)";
  progress.line("[" + e.name + "] calibration chose candidate " + std::to_string(chosen) + " " +
                e.candidates[chosen].dump() + (collapsed ? none_eligible : ""));
  if (calibration_only) {
    rewrite_canonically(e, folder);
    return folder;
  }
  run_jobs(e, folder, false, chosen, shard, progress);
  // Appends follow the job order of this invocation; a folder grown from fewer trials holds
  // them in another order. Rewritten in canonical order, the file is what one run would write.
  rewrite_canonically(e, folder);
  return folder;
}

}  // namespace mppi_jump::experiment
