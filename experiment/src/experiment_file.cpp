#include "mppi_jump/experiment/experiment_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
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

std::string formatted_number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", v);
  return text;
}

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

// The tolerances of `rule` that the object `j` sets, on top of `t` (the experiment's "success"
// object, which names the rule too, when `with_rule`; a candidate's "success" object otherwise).
void read_tolerances(const json& j, const std::string& where, const std::string& rule, bool with_rule,
                     SuccessTolerances& t) {
  if (!j.is_object()) throw InvalidSetting(where, "must be a JSON object of tolerances (got " + std::string(j.type_name()) + ")");
  BalanceRule& b = t.balance;
  const std::vector<std::pair<const char*, double*>> fields =
      rule == "cartpole_balance"
          ? std::vector<std::pair<const char*, double*>>{{"balance_angle", &b.balance_angle}, {"hold_time", &b.hold_time},
                                                          {"loss_angle", &b.loss_angle}, {"final_window", &b.final_window},
                                                          {"task_angle", &t.task_angle}}
          : std::vector<std::pair<const char*, double*>>{{"target_radius", &t.target_radius}};
  std::string allowed;
  for (const auto& [name, member] : fields) allowed += (allowed.empty() ? "" : ", ") + std::string(name);
  for (const auto& item : j.items()) {
    const std::string& key = item.key();
    if (with_rule && key == "rule") continue;
    const auto f = std::find_if(fields.begin(), fields.end(), [&](const auto& x) { return key == x.first; });
    if (f == fields.end())
      throw InvalidSetting(where + "." + key, "is not a tolerance of the " + rule + " rule (allowed: " + allowed + ")");
    const double v = json_number(item.value(), where + "." + key);
    if (!(v > 0) || !std::isfinite(v)) {
      char text[96];
      std::snprintf(text, sizeof text, "must be a number > 0, an angle in rad or a time in s (got %.17g)", v);
      throw InvalidSetting(where + "." + key, text);
    }
    *f->second = v;
  }
}

void parse_success(const json& j, Experiment& e) {
  const json& success = required_field(j, "success", "experiment");
  e.success_rule = read_field(success, "rule", "experiment.success", json_string);
  if (e.success_rule == "cartpole_balance") {
    if (e.system != "cartpole") throw InvalidSetting("experiment.success.rule", "cartpole_balance needs the cartpole");
  } else if (e.success_rule == "quadrotor_crash") {
    if (e.system != "quadrotor") throw InvalidSetting("experiment.success.rule", "quadrotor_crash needs the quadrotor");
  } else {
    throw InvalidSetting("experiment.success.rule", "must be cartpole_balance or quadrotor_crash (got " + quote_input(e.success_rule) + ")");
  }
  read_tolerances(success, "experiment.success", e.success_rule, true, e.success);
}

// ess (the default): its row and ESS threshold; matched_regime: its two rows, target and threshold.
void parse_calibration_method(const json& cal, Experiment& e) {
  const std::string where = "experiment.calibration";
  const int rows = static_cast<int>(e.rows.size());
  e.calibration_method = read_optional(cal, "method", where, std::string("ess"), json_string);
  auto refuse = [&](std::initializer_list<const char*> keys, const std::string& why) {
    for (const char* k : keys)
      if (cal.contains(k)) throw InvalidSetting(where + "." + k, why);
  };
  if (e.calibration_method == "ess") {
    refuse({"mild_row", "target_row", "target_old_rate", "min_mild_successes"},
           "belongs to the matched_regime method (this calibration's method is ess)");
    e.calibration_row = read_optional(cal, "row", where, 0, int_in("0..(rows - 1), an index of experiment.rows"));
    if (e.calibration_row < 0 || e.calibration_row >= rows)
      throw InvalidSetting("experiment.calibration.row", "must index experiment.rows");
    e.min_ess_fraction = read_optional(cal, "min_ess_fraction", where, e.min_ess_fraction, json_number);
    if (!(e.min_ess_fraction >= 0 && e.min_ess_fraction <= 1))
      throw InvalidSetting("experiment.calibration.min_ess_fraction", "must be in [0, 1]");
    e.calibration_rows = {e.calibration_row};
  } else if (e.calibration_method == "matched_regime") {
    refuse({"row", "min_ess_fraction"},
           "belongs to the ess method (matched_regime reads mild_row and target_row, and no ESS)");
    const std::string row_range = "0.." + std::to_string(rows - 1) + ", an index of experiment.rows";
    e.mild_row = read_field(cal, "mild_row", where, int_in(row_range));
    e.target_row = read_field(cal, "target_row", where, int_in(row_range));
    for (const auto& [key, v] : {std::pair{"mild_row", e.mild_row}, {"target_row", e.target_row}})
      if (v < 0 || v >= rows)
        throw InvalidSetting(where + "." + key, "must be in " + row_range + " (got " + std::to_string(v) + ")");
    if (e.mild_row == e.target_row)
      throw InvalidSetting("experiment.calibration.target_row", "must differ from mild_row (both are " +
                                                                    std::to_string(e.mild_row) + ")");
    e.target_old_rate = read_field(cal, "target_old_rate", where, json_number);
    if (!(e.target_old_rate >= 0 && e.target_old_rate <= 1))
      throw InvalidSetting("experiment.calibration.target_old_rate",
                           "must be a success rate in [0, 1] (got " + formatted_number(e.target_old_rate) + ")");
    const std::string count_range = "0.." + std::to_string(e.calibration_trials) + " (of experiment.calibration.trials)";
    e.min_mild_successes = read_field(cal, "min_mild_successes", where, int_in(count_range));
    if (e.min_mild_successes < 0 || e.min_mild_successes > e.calibration_trials)
      throw InvalidSetting("experiment.calibration.min_mild_successes",
                           "must be in " + count_range + " (got " + std::to_string(e.min_mild_successes) + ")");
    e.calibration_row = e.mild_row;
    e.calibration_rows = {e.mild_row, e.target_row};
  } else {
    throw InvalidSetting("experiment.calibration.method", "must be ess (the ESS rule, default) or matched_regime (got " +
                                                              quote_input(e.calibration_method) + ")");
  }
}

void parse_calibration(const json& j, Experiment& e) {
  const std::string where = "experiment.calibration";
  const json& cal = required_field(j, "calibration", "experiment");
  check_keys(cal, where, {"seed", "trials", "row", "min_ess_fraction", "candidates", "rule", "method", "mild_row",
                          "target_row", "target_old_rate", "min_mild_successes"});
  e.calibration_seed = read_field(cal, "seed", where, json_uint64);
  if (e.calibration_seed == e.seed) throw InvalidSetting("experiment.calibration.seed", "must differ from experiment.seed");
  e.calibration_trials = read_field(cal, "trials", where, int_in("1..10000"));
  if (e.calibration_trials < 1 || e.calibration_trials > 10000)
    throw InvalidSetting("experiment.calibration.trials", "must be in 1..10000");
  parse_calibration_method(cal, e);
  (void)read_optional(cal, "rule", where, std::string(), json_string);
  const json& candidates = required_field(cal, "candidates", where);
  if (!candidates.is_array())
    throw InvalidSetting("experiment.calibration.candidates", "must be a list of objects (got " +
                                                                  std::string(candidates.type_name()) + ")");
  for (const auto& c : candidates) {
    if (!c.is_object()) throw InvalidSetting("experiment.calibration.candidates", "must be a list of objects");
    SuccessTolerances rule = e.success;
    if (c.contains("success")) {
      read_tolerances(c["success"], "experiment.calibration.candidates[" + std::to_string(e.candidates.size()) + "].success",
                      e.success_rule, false, rule);
      e.success_overrides = true;
    }
    e.candidates.push_back(c);
    e.candidate_success.push_back(rule);
  }
  if (e.candidates.empty()) throw InvalidSetting("experiment.calibration.candidates", "must not be empty");
}

// Every combination must be valid settings before any work starts. A bad value is named with
// where it came from (which row, candidate and controller).
void check_every_trial(const Experiment& e) {
  for (std::size_t k = 0; k < e.candidates.size(); ++k)
    for (std::size_t r = 0; r < e.rows.size(); ++r)
      for (const auto& ctl : e.controllers) {
        try {
          const Config c = trial_config(e, e.candidates[k], e.rows[r], ctl, e.seed);
          (void)make_mpc_settings(c, *make_system(c));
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
    if (part == &candidate && candidate.contains("success")) {
      json settings = candidate;  // its "success" object holds tolerances, not settings
      settings.erase("success");
      apply_json(c, settings, where);
    } else {
      apply_json(c, *part, where);
    }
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
