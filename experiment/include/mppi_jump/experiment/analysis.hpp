#pragma once
// What a report says, computed from a finished folder's records (and kept trajectories): the
// calibration's choice, per row and controller the success counts with Wilson intervals,
// McNemar against old, ESS, the spread of the kept trajectories, and the paper's findings
// checked. report.hpp renders it; nothing here writes a file.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mppi_jump/experiment/calibration.hpp"
#include "mppi_jump/experiment/experiment_file.hpp"

namespace mppi_jump::experiment {

/// The trials of one row and controller.
struct Cell {
  int successes = 0, trials = 0, task_successes = 0;
  double mean_cost = 0, ess_p10 = 0, ess_median = 0, ess_p90 = 0, mean_jumps = 0;  // ESS in % of M
  long long nonfinite = 0;
  int aborted = 0;
};

/// A controller against old on the paired trials: b (only it succeeded), c (only old did) and
/// the exact McNemar p-value.
struct Pairing {
  int only_first = 0, only_old = 0;
  double p = 1;
};

/// Total variance (Fig. 6) and the mean and band, mean ± 1.96 SD across trials (Figs. 2-5), over
/// the kept trajectories of the trials that ran to the end with finite states; the others
/// (aborted) are counted. A quadrotor run that crashes (z < 0 at a kept time) is frozen at the
/// first such time, since the model has no floor and would fall on (issue 19 §4); the total
/// variance with its post-crash states is kept beside, for Fig. 6's comparison.
struct Bands {
  std::vector<std::string> names;
  std::vector<double> time;
  Matrix mean, sd;  // (states + roll) x time, crashed runs frozen
  double total_variance = 0;                  // crashed runs frozen at the crash
  double total_variance_with_post_crash = 0;  // as they ran
  int used = 0, excluded = 0, frozen = 0;
};

/// Whether bands_of freezes crashed runs: the quadrotor's crash rule (z < 0); the report then
/// gives both totals and the count of frozen runs. One predicate for the analysis and the report.
bool freezes_crashes(const Experiment& e);

/// A finding of the paper, and whether the records confirm it.
struct Verdict {
  std::string finding;
  bool confirmed = false;
  std::string evidence;
};

struct RowAnalysis {
  // The row's settings (a covariance by its first entry).
  double samples = 0, sigma_j = 0, nu = 0;
  std::map<std::string, Cell> cells;      // by controller
  std::map<std::string, Pairing> vs_old;  // every controller but old
  std::map<std::string, Pairing> vs_baseline;  // every controller with a baseline (only_old: only the baseline)
  std::map<std::string, Bands> bands;     // by controller, where the row keeps trajectories
};

/// Fig. 1's window (s): old's loss of balance counts as "shortly after a true jump" when a jump of
/// the world falls at most this long before it (choose_figure1; docs/reproduction/README.md).
inline constexpr double figure1_jump_window = 1.0;

/// Fig. 1's trial: one of the chosen row where old fails and new does not, if any.
struct Figure1Choice {
  int row = -1, trial = 0;  // row -1: no Fig. 1
  double jump_time = -1;    // the true jump before old's loss (s), when the first rule chose
  std::string why, new_outcome, old_outcome;
};

struct Analysis {
  std::vector<CandidateSummary> calibration;
  int chosen = 0;
  bool collapsed = false;  // no candidate was eligible (ess: none reached min_ess_fraction)
  std::vector<RowAnalysis> rows;
  bool any_trajectories = false;
  std::vector<Verdict> findings;         // on the success counts
  std::vector<Verdict> spread_findings;  // on the kept trajectories (Section VI.B, Figs. 2-3 and 6)
  Figure1Choice figure1;
};

/// The analysis of a complete folder `dir` (records `done`, key -> record).
Analysis analyze(const Experiment& e, const std::filesystem::path& dir, const std::map<std::string, nlohmann::json>& done);

/// The world's jump times (s) in trial `trial` of row `r` under candidate `candidate`, drawn from
/// its noise stream alone (no episode runs); new and old face the same world.
std::vector<double> true_jump_times(const Experiment& e, int candidate, int r, int trial);

/// Fig. 1's trial in e.figure1_row (records `done`, the chosen `candidate`): the first where new
/// succeeded and old lost its balance at B s with a true jump in [B - figure1_jump_window, B];
/// else the first where old failed and new succeeded; else the first where old failed; else 0.
Figure1Choice choose_figure1(const Experiment& e, const std::map<std::string, nlohmann::json>& done, int candidate);

/// summary.json's "figure1": the row, the trial, why, and the jump time when the first rule chose.
nlohmann::json figure1_summary(const Figure1Choice& f);

/// printf of one number ("%.3g"): the report's numbers, in the analysis's evidence and the files.
std::string formatted(const char* format, double value);

}  // namespace mppi_jump::experiment
