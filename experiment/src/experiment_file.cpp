#include "mppi_jump/experiment/experiment_file.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>

#include "experiments.hpp"
#include "json_fields.hpp"
#include "mppi_jump/engine/files.hpp"
#include "mppi_jump/validation.hpp"

namespace mppi_jump::experiment {

using namespace mppi_jump::engine;
using nlohmann::json;

json shipped_experiment(const std::string& name) {
  const char* text = name == "table1" ? kExperimentTable1 : name == "table2" ? kExperimentTable2 : nullptr;
  if (!text) throw InvalidSetting("target", "must be table1, table2, figures, all or merge (got " + quote_input(name) + ")");
  return json::parse(text);
}

namespace {

bool plain_name(const std::string& s) {
  return !s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_-") == std::string::npos;
}

void parse_controllers(const json& j, Experiment& e) {
  const json& controllers = required_field(j, "controllers", "experiment");
  if (!controllers.is_array())
    throw InvalidSetting("experiment.controllers", "must be a list of {name, settings} (got " +
                                                       std::string(controllers.type_name()) + ")");
  for (const auto& c : controllers) {
    check_keys(c, "experiment.controllers[]", {"name", "settings", "baseline"});
    e.controllers.push_back({read_field(c, "name", "experiment.controllers[]", json_string),
                             settings_object(c, "settings", "experiment.controllers[]"),
                             read_optional(c, "baseline", "experiment.controllers[]", std::string(), json_string)});
  }
  auto has_controller = [&](const std::string& n) {
    return std::any_of(e.controllers.begin(), e.controllers.end(), [&](const auto& c) { return c.name == n; });
  };
  if (!has_controller("new") || !has_controller("old"))
    throw InvalidSetting("experiment.controllers", "must include the paper's two, named new and old");
  std::set<std::string> names;
  for (const auto& c : e.controllers) {
    if (!names.insert(c.name).second) throw InvalidSetting("experiment.controllers", "names '" + c.name + "' twice");
    if (!plain_name(c.name))
      throw InvalidSetting("experiment.controllers[].name", "must be lower-case letters, digits, - or _ (got " + quote_input(c.name) + ")");
  }
  for (const auto& c : e.controllers) {
    if (c.baseline.empty()) continue;
    if (c.baseline == c.name || c.baseline == "old" || !has_controller(c.baseline))
      throw InvalidSetting("experiment.controllers[].baseline",
                           "must name another controller of the experiment, not old (every controller is paired "
                           "with old already) and not itself (got " + quote_input(c.baseline) + " for '" + c.name + "')");
  }
}

void parse_rows(const json& j, Experiment& e) {
  const json& rows = required_field(j, "rows", "experiment");
  if (!rows.is_array() || rows.empty()) throw InvalidSetting("experiment.rows", "must be a non-empty list");
  for (const auto& r : rows) {
    check_keys(r, "experiment.rows[]", {"label", "settings", "paper", "trajectories"});
    e.rows.push_back({read_field(r, "label", "experiment.rows[]", json_string),
                      settings_object(r, "settings", "experiment.rows[]"), r.value("paper", json()),
                      read_optional(r, "trajectories", "experiment.rows[]", false, json_bool)});
    const ExperimentRow& row = e.rows.back();
    if (row.label.empty() || row.label.find_first_of("\"\n\r|") != std::string::npos)
      throw InvalidSetting("experiment.rows[].label", "must be non-empty, without quotes, | or line breaks");
    if (!row.paper.is_null()) {
      if (!row.paper.is_object()) throw InvalidSetting("experiment.rows[].paper", "must be an object like {\"new\": 96}");
      for (const auto& [k, v] : row.paper.items())
        if (!v.is_number() || v.get<double>() < 0 || v.get<double>() > 100)
          throw InvalidSetting("experiment.rows[].paper." + k, "must be a success rate in % (0..100)");
    }
  }
}

void parse_success(const json& j, Experiment& e) {
  const json& success = required_field(j, "success", "experiment");
  e.success_rule = read_field(success, "rule", "experiment.success", json_string);
  if (e.success_rule == "cartpole_balance") {
    check_keys(success, "experiment.success", {"rule", "balance_angle", "hold_time", "loss_angle", "final_window"});
    if (e.system != "cartpole") throw InvalidSetting("experiment.success.rule", "cartpole_balance needs the cartpole");
    BalanceRule& b = e.balance;
    b.balance_angle = read_optional(success, "balance_angle", "experiment.success", b.balance_angle, json_number);
    b.hold_time = read_optional(success, "hold_time", "experiment.success", b.hold_time, json_number);
    b.loss_angle = read_optional(success, "loss_angle", "experiment.success", b.loss_angle, json_number);
    b.final_window = read_optional(success, "final_window", "experiment.success", b.final_window, json_number);
    for (double v : {b.balance_angle, b.hold_time, b.loss_angle, b.final_window})
      if (!(v > 0) || !std::isfinite(v)) throw InvalidSetting("experiment.success", "angles and times must be > 0");
  } else if (e.success_rule == "quadrotor_crash") {
    check_keys(success, "experiment.success", {"rule"});
    if (e.system != "quadrotor") throw InvalidSetting("experiment.success.rule", "quadrotor_crash needs the quadrotor");
  } else {
    throw InvalidSetting("experiment.success.rule", "must be cartpole_balance or quadrotor_crash (got " + quote_input(e.success_rule) + ")");
  }
}

void parse_calibration(const json& j, Experiment& e) {
  const std::string where = "experiment.calibration";
  const json& cal = required_field(j, "calibration", "experiment");
  check_keys(cal, where, {"seed", "trials", "row", "min_ess_fraction", "candidates", "rule"});
  e.calibration_seed = read_field(cal, "seed", where, json_uint64);
  if (e.calibration_seed == e.seed) throw InvalidSetting("experiment.calibration.seed", "must differ from experiment.seed");
  e.calibration_trials = read_field(cal, "trials", where, int_in("1..10000"));
  if (e.calibration_trials < 1 || e.calibration_trials > 10000)
    throw InvalidSetting("experiment.calibration.trials", "must be in 1..10000");
  e.calibration_row = read_optional(cal, "row", where, 0, int_in("0..(rows - 1), an index of experiment.rows"));
  if (e.calibration_row < 0 || e.calibration_row >= static_cast<int>(e.rows.size()))
    throw InvalidSetting("experiment.calibration.row", "must index experiment.rows");
  e.min_ess_fraction = read_optional(cal, "min_ess_fraction", where, e.min_ess_fraction, json_number);
  (void)read_optional(cal, "rule", where, std::string(), json_string);
  if (!(e.min_ess_fraction >= 0 && e.min_ess_fraction <= 1))
    throw InvalidSetting("experiment.calibration.min_ess_fraction", "must be in [0, 1]");
  const json& candidates = required_field(cal, "candidates", where);
  if (!candidates.is_array())
    throw InvalidSetting("experiment.calibration.candidates", "must be a list of objects (got " +
                                                                  std::string(candidates.type_name()) + ")");
  for (const auto& c : candidates) {
    if (!c.is_object()) throw InvalidSetting("experiment.calibration.candidates", "must be a list of objects");
    e.candidates.push_back(c);
  }
  if (e.candidates.empty()) throw InvalidSetting("experiment.calibration.candidates", "must not be empty");
}

// Every combination must be valid settings before any work starts. A bad value is named with
// where it came from (which row, candidate and controller).
void check_every_trial(const Experiment& e) {
  const auto system = make_system(e.system);
  for (std::size_t k = 0; k < e.candidates.size(); ++k)
    for (std::size_t r = 0; r < e.rows.size(); ++r)
      for (const auto& ctl : e.controllers) {
        try {
          (void)make_mpc_settings(trial_config(e, e.candidates[k], e.rows[r], ctl, e.seed), *system);
        } catch (const InvalidSetting& x) {
          const std::string prefix = "invalid " + x.field() + ": ";
          const std::string what = x.what();
          throw InvalidSetting(x.field(), what.substr(what.rfind(prefix, 0) == 0 ? prefix.size() : 0) +
                                              " (in experiment.rows[" + std::to_string(r) +
                                              "] with experiment.calibration.candidates[" + std::to_string(k) +
                                              "] and controller '" + ctl.name + "')");
        }
      }
}

Experiment parse_experiment_fields(const json& j) {
  check_keys(j, "experiment", {"name", "title", "system", "settings", "trials", "seed", "controllers", "rows",
                               "success", "calibration", "trajectory_stride", "figure1_row", "notes"});
  Experiment e;
  e.source = j;
  e.name = read_field(j, "name", "experiment", json_string);
  if (!plain_name(e.name))
    throw InvalidSetting("experiment.name", "must be lower-case letters, digits, - or _ (got " + quote_input(e.name) + ")");
  e.title = read_optional(j, "title", "experiment", e.name, json_string);
  (void)read_optional(j, "notes", "experiment", std::string(), json_string);
  e.system = read_field(j, "system", "experiment", json_string);
  (void)make_system(e.system);
  e.settings = settings_object(j, "settings", "experiment");
  e.trials = read_field(j, "trials", "experiment", int_in("1..1000000"));
  if (e.trials < 1 || e.trials > 1000000)
    throw InvalidSetting("experiment.trials", "must be in 1..1000000 (got " + std::to_string(e.trials) + ")");
  e.seed = read_field(j, "seed", "experiment", json_uint64);
  parse_controllers(j, e);
  parse_rows(j, e);
  parse_success(j, e);
  parse_calibration(j, e);
  e.trajectory_stride = read_optional(j, "trajectory_stride", "experiment", 5, int_in("1..2147483647"));
  if (e.trajectory_stride < 1) throw InvalidSetting("experiment.trajectory_stride", "must be >= 1");
  e.figure1_row = read_optional(j, "figure1_row", "experiment", -1, int_in("-1 (none) or an index of experiment.rows"));
  if (e.figure1_row < -1 || e.figure1_row >= static_cast<int>(e.rows.size()))
    throw InvalidSetting("experiment.figure1_row", "must index experiment.rows");
  check_every_trial(e);
  return e;
}

}  // namespace

Experiment parse_experiment(const json& j) {
  try {
    return parse_experiment_fields(j);
  } catch (const json::exception& x) {
    throw InvalidSetting("experiment", std::string("has a field of the wrong type (") + x.what() + ")");
  }
}

Experiment experiment_with_trials(json j, int trials) {
  // Only an object (or null, which becomes one) takes the count: j["trials"] on an array or a
  // number would throw out of nlohmann, an internal error instead of parse_experiment's message.
  if (trials > 0 && (j.is_object() || j.is_null())) j["trials"] = trials;
  return parse_experiment(j);
}

Experiment parse_experiment_text(std::istream& in, const std::string& path, int trials) {
  json j;
  try {
    j = json::parse(in);
  } catch (const std::exception& err) {
    throw InvalidSetting("experiment", "'" + path + "' is not valid JSON: " + shorten_echoes(err.what()));
  }
  return experiment_with_trials(std::move(j), trials);
}

Experiment read_experiment_file(const std::string& path, int trials) {
  require_readable_file("experiment", path);
  require_size_at_most("experiment", path, kSettingsFileLimit, "an experiment file");
  std::ifstream in(path);
  if (!in) throw InvalidSetting("experiment", "cannot read '" + path + "'");
  return parse_experiment_text(in, path, trials);
}

Config trial_config(const Experiment& e, const json& candidate, const ExperimentRow& row,
                    const ExperimentController& controller, std::uint64_t seed) {
  Config c = default_config(e.system);
  const std::pair<const json*, const char*> parts[] = {{&e.settings, "experiment.settings"},
                                                       {&candidate, "experiment.calibration.candidates[]"},
                                                       {&row.settings, "experiment.rows[].settings"},
                                                       {&controller.settings, "experiment.controllers[].settings"}};
  for (const auto& [part, where] : parts) {
    if (part->contains("system") || part->contains("seed"))
      throw InvalidSetting(where, "must not set system or seed (the experiment sets them)");
    apply_json(c, *part, where);
  }
  c.seed = seed;
  return c;
}

const ExperimentController& controller_named(const Experiment& e, const std::string& name) {
  for (const auto& c : e.controllers)
    if (c.name == name) return c;
  throw InvalidSetting("controller", "no controller named '" + name + "'");
}

}  // namespace mppi_jump::experiment
