#pragma once
// Experiment files (experiments/*.json): the rows and controllers of a table, its success rule,
// the calibration's candidates, and the settings of each trial.
#include <cstdint>
#include <istream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mppi_jump/engine/settings.hpp"
#include "mppi_jump/experiment/success_rules.hpp"

namespace mppi_jump::experiment {

using engine::Config;

struct ExperimentController {
  std::string name;          // "new", "old", "new-sg", ...
  nlohmann::json settings;   // Config fields
  // The controller it is a control for, beyond old: new-sg's is old-sg (the same law without
  // sampled jumps), so the report pairs them as well. Empty: paired with old only.
  std::string baseline;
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
  SuccessTolerances success; // the experiment's "success" object (the systems' defaults where it is silent)
  // Calibration: candidates of the unstated settings, tried on their own seeds. A candidate is
  // an object of settings; its "success" object (not a setting) overrides the tolerances.
  std::vector<nlohmann::json> candidates;
  std::vector<SuccessTolerances> candidate_success;  // per candidate: `success` with its overrides
  bool success_overrides = false;  // a candidate carries "success" (the report then states the rule applied)
  int calibration_trials = 10, calibration_row = 0;
  std::uint64_t calibration_seed = 0;
  // The rule that chooses the candidate (calibration.method):
  //   ess (default): on calibration_row, eligible when the median ESS of new and old is at
  //     least min_ess_fraction of M; the most successes of new + old; ties the larger ESS.
  //   matched_regime (docs/reproduction/preregistration.md §1): on mild_row and target_row,
  //     eligible when new and old each succeed at least min_mild_successes times at mild_row;
  //     the candidate whose old successes at target_row are closest to target_old_rate x
  //     calibration_trials; ties by candidate order. It never reads new at target_row, nor ESS.
  std::string calibration_method = "ess";
  double min_ess_fraction = 0.03;
  int mild_row = -1, target_row = -1, min_mild_successes = 0;
  double target_old_rate = 0;
  // The rows each candidate runs on: {calibration_row} (ess) or {mild_row, target_row}.
  std::vector<int> calibration_rows;
  int trajectory_stride = 5;  // every k-th state is kept for the figures
  int figure1_row = -1;       // the cart pole row whose trial Fig. 1 shows
  nlohmann::json source;      // the file as read (with --trials applied)
};

/// Parses and checks an experiment file; errors name the field.
Experiment parse_experiment(const nlohmann::json& json);
/// The experiments shipped with the program: "table1", "table2".
nlohmann::json shipped_experiment(const std::string& name);

/// `--experiment FILE`: the file (refused naming "experiment" if unreadable, too large or not
/// JSON), with `trials` > 0 in place of its own trial count, parsed.
Experiment read_experiment_file(const std::string& path, int trials);
/// The parsing part of read_experiment_file (`path` only names `in` in messages; fuzz/ feeds it).
Experiment parse_experiment_text(std::istream& in, const std::string& path, int trials);
/// An experiment's JSON with `trials` > 0 in place of its own trial count, parsed.
Experiment experiment_with_trials(nlohmann::json json, int trials);

/// The settings of one trial's controller: defaults, common settings, the chosen candidate
/// (without its "success" object), the row, the controller; the seed is the experiment's (or
/// the calibration's).
Config trial_config(const Experiment& e, const nlohmann::json& candidate, const ExperimentRow& row,
                    const ExperimentController& controller, std::uint64_t seed);

/// The controller called `name`, or InvalidSetting naming "controller".
const ExperimentController& controller_named(const Experiment& e, const std::string& name);

}  // namespace mppi_jump::experiment
