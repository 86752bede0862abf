#pragma once
// `mppi-jump reproduce`: the experiments of Section VI (Tables I-II, Figures 1-6), each a pure
// function of (experiment file, row, controller, trial), resumable, shardable, and reported.
// The experiment files are experiments/table1.json and experiments/table2.json (compiled in).
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mppi_jump/engine/settings.hpp"
#include "mppi_jump/system.hpp"

namespace mppi_jump::experiment {

using engine::Config;

/// Cart pole (Table I, Fig. 1): the paper's failure is losing the balance after a noise spike.
/// Balanced = within `balance_angle` of upright for `hold_time` seconds without a break; a trial
/// succeeds if it becomes balanced, never afterwards leaves `loss_angle` (the pole fell), and is
/// within `balance_angle` through the final `final_window` seconds.
struct BalanceRule {
  double balance_angle = 0.3, hold_time = 0.5, loss_angle = 1.5707963267948966, final_window = 1.0;
};
TaskOutcome cartpole_balance_outcome(const Matrix& states, double dt, const BalanceRule& rule);

/// Quadrotor (Table II): the paper's failures are crashes. A crash is the vehicle below the
/// floor (z < 0) at any step, or a flight that left the finite numbers (an aborted episode).
TaskOutcome quadrotor_crash_outcome(const Matrix& states, bool aborted);

struct ExperimentController {
  std::string name;          // "new", "old", "new-sg", ...
  nlohmann::json settings;   // Config fields
};

struct ExperimentRow {
  std::string label;
  nlohmann::json settings;   // Config fields (nu, sigma_j, samples, ...)
  nlohmann::json paper;      // {"new": 96, "old": 91}: the paper's success rates in %, or null
  bool trajectories = false; // keep every trial's states (Figures 2-6)
};

struct Experiment {
  std::string name, title, system;
  nlohmann::json settings;   // Config fields common to every row
  int trials = 100;
  std::uint64_t seed = 1;
  std::vector<ExperimentController> controllers;
  std::vector<ExperimentRow> rows;
  std::string success_rule;  // cartpole_balance | quadrotor_crash
  BalanceRule balance;
  // Calibration: candidates of the unstated settings, tried on their own seeds.
  std::vector<nlohmann::json> candidates;
  int calibration_trials = 10, calibration_row = 0;
  std::uint64_t calibration_seed = 0;
  double min_ess_fraction = 0.03;
  int trajectory_stride = 5;  // every k-th state is kept for the figures
  int figure1_row = -1;       // the cart pole row whose trial Fig. 1 shows
  nlohmann::json source;      // the file as read (with --trials applied)
};

/// Parses and checks an experiment file; errors name the field.
Experiment parse_experiment(const nlohmann::json& json);
/// The experiments shipped with the program: "table1", "table2".
nlohmann::json shipped_experiment(const std::string& name);

/// The settings of one trial's controller: defaults, common settings, the chosen candidate,
/// the row, the controller; the seed is the experiment's (or the calibration's).
Config trial_config(const Experiment& e, const nlohmann::json& candidate, const ExperimentRow& row,
                    const ExperimentController& controller, std::uint64_t seed);

struct ReproduceOptions {
  std::vector<std::string> targets;  // table1 table2 figures all | merge
  std::string out = "reproduction";
  int trials = 0;                    // 0: the experiment's own
  std::string shard;                 // "i/n"
  std::vector<std::string> merge_from;
  std::string experiment_file;       // run this experiment instead of a shipped one
  bool draw = true;                  // run scripts/figures.py after the report
};

/// Runs what `options` asks for; returns the exit status. Throws InvalidSetting on bad input.
int run_reproduce(const ReproduceOptions& options);

}  // namespace mppi_jump::experiment
