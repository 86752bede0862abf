#include "mppi_jump/experiment/reproduce.hpp"

#include <fcntl.h>
#include <omp.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <type_traits>

#include "experiments.hpp"
#include "mppi_jump/cartpole.hpp"
#include "mppi_jump/optimized/mpc.hpp"
#include "mppi_jump/validation.hpp"
#include "mppi_jump/engine/files.hpp"
#include "mppi_jump/engine/provenance.hpp"
#include "mppi_jump/engine/statistics.hpp"

namespace mppi_jump::experiment {

using namespace mppi_jump::engine;

namespace fs = std::filesystem;
using nlohmann::json;

// ---------------------------------------------------------------------------------------------
// Success rules (Section VI's failures)

TaskOutcome cartpole_balance_outcome(const Matrix& states, double dt, const BalanceRule& rule) {
  const Eigen::Index T = states.cols() - 1;
  const auto hold = static_cast<Eigen::Index>(std::ceil(rule.hold_time / dt - 1e-9));
  const auto window = static_cast<Eigen::Index>(std::ceil(rule.final_window / dt - 1e-9));
  auto angle = [&](Eigen::Index t) { return std::abs(angle_from_upright(states(2, t))); };
  // First balanced: the first step that ends `hold` consecutive steps within the band.
  Eigen::Index run = 0, balanced_at = -1;
  for (Eigen::Index t = 0; t <= T && balanced_at < 0; ++t) {
    run = angle(t) <= rule.balance_angle ? run + 1 : 0;
    if (run > hold) balanced_at = t;
  }
  char text[200];
  if (balanced_at < 0) return {false, "never balanced"};
  for (Eigen::Index t = balanced_at; t <= T; ++t)
    if (angle(t) > rule.loss_angle) {
      std::snprintf(text, sizeof text, "balanced at %.2f s, lost at %.2f s (%.2f rad from upright)",
                    balanced_at * dt, t * dt, angle(t));
      return {false, text};
    }
  double worst = 0;
  for (Eigen::Index t = std::max<Eigen::Index>(0, T - window); t <= T; ++t) worst = std::max(worst, angle(t));
  if (T < window || worst > rule.balance_angle) {
    std::snprintf(text, sizeof text, "not balanced at the end (%.2f rad from upright in the final %.2f s)",
                  worst, rule.final_window);
    return {false, text};
  }
  std::snprintf(text, sizeof text, "balanced from %.2f s to the end", balanced_at * dt);
  return {true, text};
}

TaskOutcome quadrotor_crash_outcome(const Matrix& states, bool aborted) {
  for (Eigen::Index t = 0; t < states.cols(); ++t)
    if (states(2, t) < 0) return {false, "crash: below the floor (z < 0) at step " + std::to_string(t)};
  if (aborted) return {false, "crash: the state left the finite numbers"};
  return {true, "no crash"};
}

// ---------------------------------------------------------------------------------------------
// Experiment files

namespace {

const json& field(const json& j, const std::string& key, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) throw InvalidSetting(where + "." + key, "is missing");
  return j.at(key);
}

// Strict: no boolean read as a number, no 2.5 or 2^32 + 1 read as an int, no -1 as a seed.
template <class T>
T typed(const json& j, const std::string& name) {
  if constexpr (std::is_same_v<T, int>) return json_int(j, name);
  else if constexpr (std::is_same_v<T, std::uint64_t>) return json_uint64(j, name);
  else if constexpr (std::is_same_v<T, double>) return json_number(j, name);
  else if constexpr (std::is_same_v<T, bool>) return json_bool(j, name);
  else if constexpr (std::is_same_v<T, std::string>) return json_string(j, name);
  else {
    static_assert(std::is_same_v<T, json>);
    return j;
  }
}

// An optional field: its default when absent, else checked as typed() does.
template <class T>
T optional_field(const json& j, const std::string& key, const std::string& where, T fallback) {
  return j.is_object() && j.contains(key) ? typed<T>(j.at(key), where + "." + key) : fallback;
}

int optional_int(const json& j, const std::string& key, const std::string& where, int fallback,
                 const std::string& allowed) {
  return j.is_object() && j.contains(key) ? json_int(j.at(key), where + "." + key, allowed) : fallback;
}

json optional_object(const json& j, const std::string& key, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) return json::object();
  if (!j.at(key).is_object())
    throw InvalidSetting(where + "." + key, "must be a JSON object of settings (got " + std::string(j.at(key).type_name()) + ")");
  return j.at(key);
}

void check_keys(const json& j, const std::string& where, std::initializer_list<const char*> allowed) {
  if (!j.is_object()) throw InvalidSetting(where, "must be a JSON object");
  for (const auto& item : j.items()) {
    // Not a structured binding: clang 14 cannot capture one in a lambda (scripts/test.sh's
    // TSan and fuzz builds use it).
    const std::string& key = item.key();
    if (std::none_of(allowed.begin(), allowed.end(), [&](const char* a) { return key == a; }))
      throw InvalidSetting(where + "." + key, "is not a known field");
  }
}

}  // namespace

json shipped_experiment(const std::string& name) {
  const char* text = name == "table1" ? kExperimentTable1 : name == "table2" ? kExperimentTable2 : nullptr;
  if (!text) throw InvalidSetting("target", "must be table1, table2, figures, all or merge (got " + quote_input(name) + ")");
  return json::parse(text);
}

namespace {
Experiment parse_experiment_fields(const json& j);
}

Experiment parse_experiment(const json& j) {
  try {
    return parse_experiment_fields(j);
  } catch (const json::exception& x) {
    throw InvalidSetting("experiment", std::string("has a field of the wrong type (") + x.what() + ")");
  }
}

namespace {
bool plain_name(const std::string& s) {
  return !s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_-") == std::string::npos;
}

Experiment parse_experiment_fields(const json& j) {
  check_keys(j, "experiment", {"name", "title", "system", "settings", "trials", "seed", "controllers", "rows",
                               "success", "calibration", "trajectory_stride", "figure1_row", "notes"});
  Experiment e;
  e.source = j;
  e.name = typed<std::string>(field(j, "name", "experiment"), "experiment.name");
  if (!plain_name(e.name))
    throw InvalidSetting("experiment.name", "must be lower-case letters, digits, - or _ (got " + quote_input(e.name) + ")");
  e.title = optional_field<std::string>(j, "title", "experiment", e.name);
  (void)optional_field<std::string>(j, "notes", "experiment", "");
  e.system = typed<std::string>(field(j, "system", "experiment"), "experiment.system");
  (void)make_system(e.system);
  e.settings = optional_object(j, "settings", "experiment");
  e.trials = json_int(field(j, "trials", "experiment"), "experiment.trials", "1..1000000");
  if (e.trials < 1 || e.trials > 1000000)
    throw InvalidSetting("experiment.trials", "must be in 1..1000000 (got " + std::to_string(e.trials) + ")");
  e.seed = typed<std::uint64_t>(field(j, "seed", "experiment"), "experiment.seed");
  const json& controllers = field(j, "controllers", "experiment");
  if (!controllers.is_array())
    throw InvalidSetting("experiment.controllers", "must be a list of {name, settings} (got " +
                                                       std::string(controllers.type_name()) + ")");
  for (const auto& c : controllers) {
    check_keys(c, "experiment.controllers[]", {"name", "settings"});
    e.controllers.push_back({typed<std::string>(field(c, "name", "experiment.controllers[]"), "experiment.controllers[].name"),
                             optional_object(c, "settings", "experiment.controllers[]")});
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
  const json& rows = field(j, "rows", "experiment");
  if (!rows.is_array() || rows.empty()) throw InvalidSetting("experiment.rows", "must be a non-empty list");
  for (const auto& r : rows) {
    check_keys(r, "experiment.rows[]", {"label", "settings", "paper", "trajectories"});
    e.rows.push_back({typed<std::string>(field(r, "label", "experiment.rows[]"), "experiment.rows[].label"),
                      optional_object(r, "settings", "experiment.rows[]"), r.value("paper", json()),
                      optional_field<bool>(r, "trajectories", "experiment.rows[]", false)});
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
  const json& success = field(j, "success", "experiment");
  e.success_rule = typed<std::string>(field(success, "rule", "experiment.success"), "experiment.success.rule");
  if (e.success_rule == "cartpole_balance") {
    check_keys(success, "experiment.success", {"rule", "balance_angle", "hold_time", "loss_angle", "final_window"});
    if (e.system != "cartpole") throw InvalidSetting("experiment.success.rule", "cartpole_balance needs the cartpole");
    e.balance.balance_angle = optional_field<double>(success, "balance_angle", "experiment.success", e.balance.balance_angle);
    e.balance.hold_time = optional_field<double>(success, "hold_time", "experiment.success", e.balance.hold_time);
    e.balance.loss_angle = optional_field<double>(success, "loss_angle", "experiment.success", e.balance.loss_angle);
    e.balance.final_window = optional_field<double>(success, "final_window", "experiment.success", e.balance.final_window);
    for (double v : {e.balance.balance_angle, e.balance.hold_time, e.balance.loss_angle, e.balance.final_window})
      if (!(v > 0) || !std::isfinite(v)) throw InvalidSetting("experiment.success", "angles and times must be > 0");
  } else if (e.success_rule == "quadrotor_crash") {
    check_keys(success, "experiment.success", {"rule"});
    if (e.system != "quadrotor") throw InvalidSetting("experiment.success.rule", "quadrotor_crash needs the quadrotor");
  } else {
    throw InvalidSetting("experiment.success.rule", "must be cartpole_balance or quadrotor_crash (got " + quote_input(e.success_rule) + ")");
  }
  const json& cal = field(j, "calibration", "experiment");
  check_keys(cal, "experiment.calibration", {"seed", "trials", "row", "min_ess_fraction", "candidates", "rule"});
  e.calibration_seed = typed<std::uint64_t>(field(cal, "seed", "experiment.calibration"), "experiment.calibration.seed");
  if (e.calibration_seed == e.seed) throw InvalidSetting("experiment.calibration.seed", "must differ from experiment.seed");
  e.calibration_trials = json_int(field(cal, "trials", "experiment.calibration"), "experiment.calibration.trials", "1..10000");
  if (e.calibration_trials < 1 || e.calibration_trials > 10000)
    throw InvalidSetting("experiment.calibration.trials", "must be in 1..10000");
  e.calibration_row = optional_int(cal, "row", "experiment.calibration", 0, "0..(rows - 1), an index of experiment.rows");
  if (e.calibration_row < 0 || e.calibration_row >= static_cast<int>(e.rows.size()))
    throw InvalidSetting("experiment.calibration.row", "must index experiment.rows");
  e.min_ess_fraction = optional_field<double>(cal, "min_ess_fraction", "experiment.calibration", e.min_ess_fraction);
  (void)optional_field<std::string>(cal, "rule", "experiment.calibration", "");
  if (!(e.min_ess_fraction >= 0 && e.min_ess_fraction <= 1))
    throw InvalidSetting("experiment.calibration.min_ess_fraction", "must be in [0, 1]");
  const json& candidates = field(cal, "candidates", "experiment.calibration");
  if (!candidates.is_array())
    throw InvalidSetting("experiment.calibration.candidates", "must be a list of objects (got " +
                                                                  std::string(candidates.type_name()) + ")");
  for (const auto& c : candidates) {
    if (!c.is_object()) throw InvalidSetting("experiment.calibration.candidates", "must be a list of objects");
    e.candidates.push_back(c);
  }
  if (e.candidates.empty()) throw InvalidSetting("experiment.calibration.candidates", "must not be empty");
  e.trajectory_stride = optional_int(j, "trajectory_stride", "experiment", 5, "1..2147483647");
  if (e.trajectory_stride < 1) throw InvalidSetting("experiment.trajectory_stride", "must be >= 1");
  e.figure1_row = optional_int(j, "figure1_row", "experiment", -1, "-1 (none) or an index of experiment.rows");
  if (e.figure1_row < -1 || e.figure1_row >= static_cast<int>(e.rows.size()))
    throw InvalidSetting("experiment.figure1_row", "must index experiment.rows");
  // Every combination must be valid settings before any work starts.
  // A bad value is named with where it came from (which row, candidate and controller).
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
  return e;
}

}  // namespace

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

// ---------------------------------------------------------------------------------------------
// One trial

namespace {

struct Job {
  bool calibration = false;
  int row = 0;  // the candidate's index in calibration
  int trial = 0;
  int controller = 0;
};

std::string job_key(bool calibration, int row, const std::string& controller, int trial) {
  return std::string(calibration ? "c" : "t") + "/" + std::to_string(row) + "/" + controller + "/" + std::to_string(trial);
}

std::string trajectory_name(int row, const std::string& controller, int trial) {
  return "trajectories/r" + std::to_string(row) + "-" + controller + "-t" + std::to_string(trial) + ".csv";
}

struct Trial {
  json record;
  EpisodeResult episode;
};

Trial run_trial(const Experiment& e, const System& system, const json& candidate, const ExperimentRow& row,
                const ExperimentController& controller, int trial, std::uint64_t seed) {
  const Config c = trial_config(e, candidate, row, controller, seed);
  const MpcSettings settings = make_mpc_settings(c, system, static_cast<std::uint64_t>(trial));
  Trial t;
  t.episode = optimized::run_episode(system, settings);
  const EpisodeResult& ep = t.episode;
  const TaskOutcome outcome = e.success_rule == "cartpole_balance"
                                  ? (ep.aborted ? TaskOutcome{false, "aborted: " + ep.abort_reason}
                                                : cartpole_balance_outcome(ep.states, c.dt, e.balance))
                                  : quadrotor_crash_outcome(ep.states, ep.aborted);
  int jumps = 0;
  for (char j : ep.true_jumps) jumps += j;
  const Vector last = ep.states.col(ep.states.cols() - 1);
  t.record = {{"controller", controller.name},
              {"trial", trial},
              {"success", outcome.success},
              {"outcome", outcome.reason},
              {"task_success", ep.outcome.success},
              {"task", ep.outcome.reason},
              {"running_cost", ep.running_cost},
              {"steps_executed", ep.controls.cols()},
              {"true_jumps", jumps},
              {"nonfinite_samples", ep.nonfinite_samples},
              // An episode aborted before its first iteration averaged nothing: ESS 0.
              {"ess_min", ep.effective_sample_sizes.empty() ? 0.0 : ep.min_effective_sample_size},
              {"ess_p10", ep.effective_sample_sizes.empty() ? 0.0 : quantile(ep.effective_sample_sizes, 0.1)},
              {"ess_median", ep.effective_sample_sizes.empty() ? 0.0 : median(ep.effective_sample_sizes)},
              {"ess_p90", ep.effective_sample_sizes.empty() ? 0.0 : quantile(ep.effective_sample_sizes, 0.9)},
              {"samples", c.samples},
              {"aborted", ep.aborted},
              {"final_state", std::vector<double>(last.data(), last.data() + last.size())}};
  return t;
}

// ---------------------------------------------------------------------------------------------
// A results folder: manifest.json, calibration.jsonl, trials.jsonl, trajectories/

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A number of a record that may be null (NaN written by nlohmann as null).
double number_of(const json& r, const char* key) {
  const json& v = r.at(key);
  return v.is_null() ? std::nan("") : v.get<double>();
}

// The fields every trial record must have, and their JSON types (numbers may be null: NaN).
bool record_has_schema(const json& r) {
  if (!r.is_object()) return false;
  for (const char* k : {"key", "phase", "controller", "outcome", "task"})
    if (!r.contains(k) || !r[k].is_string()) return false;
  for (const char* k : {"row", "trial", "samples", "true_jumps", "nonfinite_samples", "steps_executed"})
    if (!r.contains(k) || !r[k].is_number_integer()) return false;
  for (const char* k : {"success", "task_success", "aborted"})
    if (!r.contains(k) || !r[k].is_boolean()) return false;
  for (const char* k : {"running_cost", "ess_min", "ess_p10", "ess_median", "ess_p90"})
    if (!r.contains(k) || !(r[k].is_number() || r[k].is_null())) return false;
  return r.contains("final_state") && r["final_state"].is_array();
}

bool timing_has_schema(const json& r) {
  return r.is_object() && r.contains("key") && r["key"].is_string() && r.contains("seconds") &&
         r["seconds"].is_number() && r.contains("threads") && r["threads"].is_number_integer();
}

// Reads the records of a .jsonl file; a last line without its newline is an interrupted append
// and is cut off (the trial reruns); any other malformed line, or a record without the fields
// of this version, is refused naming the file and line.
std::vector<json> read_records(const fs::path& p, bool repair, bool (*schema)(const json&) = record_has_schema) {
  std::vector<json> records;
  if (!fs::exists(p)) return records;
  if (fs::is_directory(p)) throw InvalidSetting("results", "'" + p.string() + "' is a directory");
  const std::string text = read_text(p);
  std::size_t start = 0, line = 1;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    if (end == std::string::npos) {
      if (repair) fs::resize_file(p, start);
      break;
    }
    try {
      records.push_back(json::parse(text.substr(start, end - start)));
      if (!schema(records.back())) throw std::runtime_error("schema");
    } catch (const std::exception&) {
      throw InvalidSetting("results", "'" + p.string() + "' line " + std::to_string(line) +
                                          " is corrupted or from another version; delete the folder or that line to go on");
    }
    start = end + 1;
    ++line;
  }
  return records;
}

void append_record(const fs::path& p, const json& record) {
  const std::string line = record.dump() + "\n";
  const int fd = ::open(p.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  if (fd < 0) throw InvalidSetting("out", "cannot append to '" + p.string() + "'");
  const ssize_t written = ::write(fd, line.data(), line.size());
  const bool ok = written == static_cast<ssize_t>(line.size()) && ::fsync(fd) == 0;
  ::close(fd);
  if (!ok) throw InvalidSetting("out", "cannot append to '" + p.string() + "' (disk full?)");
}

void require_writable_folder(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw InvalidSetting("out", "cannot create the folder '" + dir.string() + "'" + (ec ? ": " + ec.message() : ""));
  const fs::path probe = dir / (".write-test." + std::to_string(::getpid()));
  {
    std::ofstream out(probe);
    if (!(out << "x")) throw InvalidSetting("out", "cannot write in '" + dir.string() + "'");
  }
  fs::remove(probe, ec);
}

struct Shard {
  int index = 0, count = 1;
};

Shard parse_shard(const std::string& text) {
  if (text.empty()) return {};
  Shard s;
  char slash = 0;
  std::istringstream in(text);
  if (!(in >> s.index >> slash >> s.count) || slash != '/' || !in.eof() || s.count < 1 || s.count > 100000 ||
      s.index < 0 || s.index >= s.count)
    throw InvalidSetting("shard", "must be i/n with 0 <= i < n (got " + quote_input(text) + ")");
  return s;
}

// The folder's identity: the experiment without its trial count (trial t's result does not
// depend on how many trials there are, so a folder grows from 25 to 100 trials without rerunning
// the first 25), and the shard.
json manifest_of(const Experiment& e, const Shard& shard) {
  json experiment = e.source;
  experiment.erase("trials");
  json m = {{"format", 1}, {"experiment", experiment}};
  if (shard.count > 1) m["shard"] = std::to_string(shard.index) + "/" + std::to_string(shard.count);
  return m;
}

// Creates the folder's manifest, or checks that the folder was started with the same arguments.
void claim_folder(const fs::path& dir, const json& manifest) {
  require_writable_folder(dir);
  const fs::path p = dir / "manifest.json";
  if (fs::exists(p)) {
    json previous;
    try {
      previous = json::parse(read_text(p));
    } catch (const json::exception&) {
      throw InvalidSetting("out", "'" + p.string() + "' is corrupted; use another --out");
    }
    if (!previous.is_object() || previous.value("format", json()) != manifest["format"])
      throw InvalidSetting("out", "'" + p.string() + "' has format " +
                                      shorten_echoes(previous.is_object() && previous.contains("format") ? previous["format"].dump() : "none") +
                                      ", expected " + manifest["format"].dump() +
                                      " (a folder of another version of mppi-jump); use another --out");
    if (previous != manifest)
      throw InvalidSetting("out", "'" + dir.string() + "' holds a run with other arguments (the experiment or "
                                  "--shard differ); use another --out, or the same arguments to resume");
    return;
  }
  write_file_atomically(p.string(), [&](std::ostream& out) { out << manifest.dump(2) << '\n'; });
}

struct Progress {
  bool tty = false, enabled = true;
  std::string label;
  long total = 0, done = 0, ran = 0;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  void tick() {
    ++done;
    ++ran;
    if (!tty || !enabled) return;
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double rate = ran / std::max(s, 1e-9);
    const double left = (total - done) / std::max(rate, 1e-12);
    std::fprintf(stderr, "\r%s: %ld/%ld trials, %.2f/s, %02d:%02d:%02d left   ", label.c_str(), done, total, rate,
                 static_cast<int>(left / 3600), static_cast<int>(left / 60) % 60, static_cast<int>(left) % 60);
    if (done == total) std::fprintf(stderr, "\n");
  }
  void line(const std::string& text) const {
    if (!enabled) return;
    if (tty) std::fprintf(stderr, "\r\033[K");
    std::fprintf(stderr, "%s\n", text.c_str());
  }
};

const ExperimentController& controller_named(const Experiment& e, const std::string& name) {
  for (const auto& c : e.controllers)
    if (c.name == name) return c;
  throw InvalidSetting("controller", "no controller named '" + name + "'");
}

// The calibration's candidates: per candidate and controller, successes and median ESS.
struct CandidateSummary {
  std::map<std::string, int> successes;
  std::map<std::string, double> ess_fraction;  // median over trials of the per-trial median ESS / M
  double min_ess_fraction = 0;
  int total = 0;
};

std::vector<std::string> calibrated_controllers() { return {"new", "old"}; }

std::vector<CandidateSummary> summarize_calibration(const Experiment& e, const std::map<std::string, json>& done) {
  std::vector<CandidateSummary> out(e.candidates.size());
  for (std::size_t k = 0; k < e.candidates.size(); ++k) {
    out[k].min_ess_fraction = 1e300;
    for (const auto& name : calibrated_controllers()) {
      std::vector<double> ess;
      int s = 0;
      for (int t = 0; t < e.calibration_trials; ++t) {
        const json& r = done.at(job_key(true, static_cast<int>(k), name, t));
        s += r.at("success").get<bool>() && r.at("task_success").get<bool>();
        ess.push_back(number_of(r, "ess_median") / r.at("samples").get<double>());
      }
      out[k].successes[name] = s;
      out[k].ess_fraction[name] = median(ess);
      out[k].min_ess_fraction = std::min(out[k].min_ess_fraction, median(ess));
      out[k].total += s;
    }
  }
  return out;
}

// The written rule (experiments/*.json "calibration.rule"): candidates whose median ESS is at
// least min_ess_fraction of M for both controllers are eligible (all are, if none is); of
// those, the most successes of new + old on the calibration row; ties: the larger ESS, then
// the earlier candidate.
int choose_candidate(const Experiment& e, const std::vector<CandidateSummary>& s, bool* collapsed) {
  std::vector<int> eligible;
  for (std::size_t k = 0; k < s.size(); ++k)
    if (s[k].min_ess_fraction >= e.min_ess_fraction) eligible.push_back(static_cast<int>(k));
  *collapsed = eligible.empty();
  if (eligible.empty())
    for (std::size_t k = 0; k < s.size(); ++k) eligible.push_back(static_cast<int>(k));
  int best = eligible[0];
  for (int k : eligible)
    if (s[k].total > s[best].total || (s[k].total == s[best].total && s[k].min_ess_fraction > s[best].min_ess_fraction))
      best = k;
  return best;
}

std::string fmt(const char* format, double a) {
  char b[64];
  std::snprintf(b, sizeof b, format, a);
  return b;
}

std::string percent(int k, int n) { return fmt("%.0f%%", 100.0 * k / n); }

// Roll angle of the quadrotor's quaternion (w, x, y, z) at states 6..9.
double roll_of(const Vector& s) {
  return std::atan2(2.0 * (s[6] * s[7] + s[8] * s[9]), 1.0 - 2.0 * (s[7] * s[7] + s[8] * s[8]));
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Running an experiment into its folder

namespace {

struct Folder {
  fs::path dir;
  std::map<std::string, json> done;  // key -> record
};

Folder load_folder(const fs::path& dir, bool repair) {
  Folder f;
  f.dir = dir;
  for (const char* file : {"calibration.jsonl", "trials.jsonl"})
    for (auto& r : read_records(dir / file, repair)) f.done[r.at("key").get<std::string>()] = r;
  if (repair) (void)read_records(dir / "timing.jsonl", true, timing_has_schema);  // cut an interrupted append
  return f;
}

// Shard i of n owns the (row, trial) pairs whose index t·rows + r is i modulo n: a function of
// the pair alone (not of the trial count), consecutive pairs in different shards.
bool owned(const Shard& shard, int row, int trial, int rows) {
  return (static_cast<long long>(trial) * rows + row) % shard.count == shard.index;
}

// The jobs of a phase: rows (calibration: candidates) x trials x controllers.
struct Phase {
  int rows, trials;
  std::vector<std::string> names;
};

Phase phase_of(const Experiment& e, bool calibration) {
  Phase p{calibration ? static_cast<int>(e.candidates.size()) : static_cast<int>(e.rows.size()),
          calibration ? e.calibration_trials : e.trials, {}};
  if (calibration)
    p.names = calibrated_controllers();
  else
    for (const auto& c : e.controllers) p.names.push_back(c.name);
  return p;
}

// Runs every job of `phase` that the folder does not hold and the shard owns.
void run_jobs(const Experiment& e, Folder& folder, bool calibration, int chosen, const Shard& shard,
              Progress& progress) {
  const auto system = make_system(e.system);
  const auto [rows, trials, names] = phase_of(e, calibration);
  const fs::path file = folder.dir / (calibration ? "calibration.jsonl" : "trials.jsonl");
  fs::path timing = folder.dir / "timing.jsonl";
  // Trial-major: every row gets trial t before any row gets trial t + 1, so an interrupted run
  // holds a complete prefix of trials (a report with --trials t is possible at any time).
  for (int t = 0; t < trials; ++t) {
    for (int r = 0; r < rows; ++r) {
      const ExperimentRow& row = calibration ? e.rows[e.calibration_row] : e.rows[r];
      const json& candidate = calibration ? e.candidates[r] : e.candidates[chosen];
      // Calibration runs whole in every shard (it is small, and every shard needs its choice).
      if (!calibration && !owned(shard, r, t, rows)) continue;
      for (const auto& name : names) {
        const std::string key = job_key(calibration, r, name, t);
        const bool wants_trajectory = !calibration && row.trajectories;
        if (folder.done.count(key) && (!wants_trajectory || fs::exists(folder.dir / trajectory_name(r, name, t)))) {
          continue;
        }
        const auto start = std::chrono::steady_clock::now();
        Trial trial = run_trial(e, *system, candidate, row, controller_named(e, name), t,
                                calibration ? e.calibration_seed : e.seed);
        json record = {{"key", key}, {"phase", calibration ? "calibration" : "table"}, {"row", r}};
        record.update(trial.record);
        if (wants_trajectory) {
          fs::create_directories(folder.dir / "trajectories");
          const Config c = trial_config(e, candidate, row, controller_named(e, name), e.seed);
          write_file_atomically((folder.dir / trajectory_name(r, name, t)).string(), [&](std::ostream& out) {
            out << "t";
            for (const auto& s : system->state_names()) out << ',' << s;
            out << '\n';
            const Matrix& x = trial.episode.states;
            for (Eigen::Index k = 0; k < x.cols(); k += e.trajectory_stride) {
              out << k * c.dt;
              for (Eigen::Index i = 0; i < x.rows(); ++i) out << ',' << x(i, k);
              out << '\n';
            }
          });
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
                    std::to_string(progress.done) + "/" + std::to_string(progress.total) + " episodes this run)");
  }
}

long count_jobs(const Experiment& e, const Folder& f, const Shard& shard) {
  long n = 0;
  for (int k = 0; k < static_cast<int>(e.candidates.size()); ++k)
    for (int t = 0; t < e.calibration_trials; ++t)
      for (const auto& name : calibrated_controllers()) n += !f.done.count(job_key(true, k, name, t));
  for (int r = 0; r < static_cast<int>(e.rows.size()); ++r)
    for (int t = 0; t < e.trials; ++t)
      if (owned(shard, r, t, static_cast<int>(e.rows.size())))
        for (const auto& c : e.controllers) n += !f.done.count(job_key(false, r, c.name, t));
  return n;
}

// Records in canonical order (trial, row, controller as listed): the order one
// uninterrupted process appends them in; a merge or a resume writes the same bytes.
std::vector<const json*> canonical(const Experiment& e, const std::map<std::string, json>& done, bool calibration) {
  std::vector<const json*> out;
  const auto [rows, trials, names] = phase_of(e, calibration);
  for (int t = 0; t < trials; ++t)
    for (int r = 0; r < rows; ++r)
      for (const auto& n : names) {
        auto it = done.find(job_key(calibration, r, n, t));
        if (it != done.end()) out.push_back(&it->second);
      }
  return out;
}

// Rewrites calibration.jsonl and trials.jsonl with every record held, in canonical order over
// all trial indices present.
void rewrite_canonically(const Experiment& e, const Folder& f) {
  Experiment all = e;
  all.trials = 0;
  for (const auto& [key, r] : f.done)
    if (r["phase"] == "table") all.trials = std::max(all.trials, r["trial"].get<int>() + 1);
  for (const bool cal : {true, false}) {
    const fs::path p = f.dir / (cal ? "calibration.jsonl" : "trials.jsonl");
    std::string text;
    for (const json* r : canonical(all, f.done, cal)) text += r->dump() + "\n";
    if (fs::exists(p) && read_text(p) == text) continue;
    write_file_atomically(p.string(), [&](std::ostream& os) { os << text; });
  }
}

bool complete(const Experiment& e, const std::map<std::string, json>& done) {
  return canonical(e, done, true).size() == e.candidates.size() * calibrated_controllers().size() * e.calibration_trials &&
         canonical(e, done, false).size() == e.rows.size() * e.controllers.size() * e.trials;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// The report

namespace {

struct Cell {
  int successes = 0, trials = 0, task_successes = 0;
  double mean_cost = 0, ess_p10 = 0, ess_median = 0, ess_p90 = 0, mean_jumps = 0;
  long long nonfinite = 0;
  int aborted = 0;
};

Cell cell_of(const Experiment& e, const std::map<std::string, json>& done, int r, const std::string& name) {
  Cell c;
  std::vector<double> ess;
  for (int t = 0; t < e.trials; ++t) {
    const json& rec = done.at(job_key(false, r, name, t));
    c.successes += rec.at("success").get<bool>();
    c.task_successes += rec.at("task_success").get<bool>();
    c.mean_cost += number_of(rec, "running_cost") / e.trials;
    c.mean_jumps += rec.at("true_jumps").get<double>() / e.trials;
    c.nonfinite += rec.at("nonfinite_samples").get<long long>();
    c.aborted += rec.at("aborted").get<bool>();
    ess.push_back(100.0 * number_of(rec, "ess_median") / rec.at("samples").get<double>());
  }
  c.trials = e.trials;
  c.ess_p10 = quantile(ess, 0.1);
  c.ess_median = median(ess);
  c.ess_p90 = quantile(ess, 0.9);
  return c;
}

struct Pairing {
  int only_first = 0, only_old = 0;
  double p = 1;
};

Pairing pair_with_old(const Experiment& e, const std::map<std::string, json>& done, int r, const std::string& name) {
  Pairing p;
  for (int t = 0; t < e.trials; ++t) {
    const bool a = done.at(job_key(false, r, name, t))["success"].get<bool>();
    const bool b = done.at(job_key(false, r, "old", t))["success"].get<bool>();
    p.only_first += a && !b;
    p.only_old += b && !a;
  }
  p.p = mcnemar_p_value(p.only_first, p.only_old);
  return p;
}

double setting_number(const Experiment& e, const ExperimentRow& row, const std::string& key) {
  const Config c = trial_config(e, e.candidates[0], row, e.controllers[0], e.seed);
  const json j = to_json(c);
  const json& v = j.at(key);
  // A covariance given as a list (diagonal) or a matrix is compared by its first entry.
  if (v.is_number()) return v.get<double>();
  return v.at(0).is_number() ? v.at(0).get<double>() : v.at(0).at(0).get<double>();
}

// Total variance (Fig. 6) and the mean and 95 % band (Figs. 2-5) over the kept trajectories of
// the trials that ran to the end with finite states; the others (aborted: a crash) are counted.
struct Bands {
  std::vector<std::string> names;
  std::vector<double> time;
  Matrix mean, sd;  // (states + roll) x time
  double total_variance = 0;
  int used = 0, excluded = 0;
};

// A kept trajectory: rows of numbers, "nan"/"inf" allowed (an aborted episode's last state).
Matrix read_trajectory(const fs::path& p, std::vector<std::string>& header) {
  std::ifstream in(p);
  std::string line;
  if (!in || !std::getline(in, line)) throw InvalidSetting("results", "the trajectory '" + p.string() + "' is missing");
  header.clear();
  std::stringstream hs(line);
  for (std::string item; std::getline(hs, item, ',');) header.push_back(item);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream ls(line);
    for (std::string item; std::getline(ls, item, ',');) {
      char* end = nullptr;
      const double v = std::strtod(item.c_str(), &end);
      if (item.empty() || *end != '\0') throw InvalidSetting("results", "the trajectory '" + p.string() + "' is corrupted");
      row.push_back(v);
    }
    if (row.size() != header.size()) throw InvalidSetting("results", "the trajectory '" + p.string() + "' is corrupted");
    rows.push_back(row);
  }
  Matrix m(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(header.size()));
  for (std::size_t r = 0; r < rows.size(); ++r)
    for (std::size_t c = 0; c < header.size(); ++c) m(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = rows[r][c];
  return m;
}

Bands bands_of(const Experiment& e, const fs::path& dir, int r, const std::string& controller) {
  Bands b;
  std::vector<Matrix> runs;
  Eigen::Index longest = 0;
  std::vector<Matrix> all;
  for (int t = 0; t < e.trials; ++t) {
    std::vector<std::string> header;
    all.push_back(read_trajectory(dir / trajectory_name(r, controller, t), header));
    if (b.names.empty()) b.names.assign(header.begin() + 1, header.end());
    longest = std::max(longest, all.back().rows());
  }
  for (const Matrix& m : all) {
    if (m.rows() == longest && m.allFinite())
      runs.push_back(m);
    else
      ++b.excluded;
  }
  b.used = static_cast<int>(runs.size());
  const bool roll = e.system == "quadrotor";
  const Eigen::Index n = static_cast<Eigen::Index>(b.names.size());
  const Eigen::Index k = n + (roll ? 1 : 0);
  if (roll) b.names.push_back("roll");
  const Eigen::Index T = runs.empty() ? 0 : longest;
  b.mean = Matrix::Zero(k, T);
  b.sd = Matrix::Zero(k, T);
  for (Eigen::Index t = 0; t < T; ++t) b.time.push_back(runs[0](t, 0));
  const double K = static_cast<double>(runs.size());
  for (Eigen::Index t = 0; t < T; ++t) {
    for (Eigen::Index i = 0; i < k; ++i) {
      std::vector<double> v;
      for (const Matrix& m : runs) {
        const Vector s = m.row(t).segment(1, n).transpose();
        v.push_back(i < n ? s[i] : roll_of(s));
      }
      double mean = 0, ss = 0;  // two passes: the sample variance without cancellation
      for (double x : v) mean += x / K;
      for (double x : v) ss += (x - mean) * (x - mean);
      const double var = K > 1 ? ss / (K - 1) : 0.0;
      b.mean(i, t) = mean;
      b.sd(i, t) = std::sqrt(var);
      if (i < n) b.total_variance += var;  // the states only, not the derived roll
    }
  }
  return b;
}

std::string provenance_line() {
  return std::string("commit ") + build_commit() + ", g++ " + __VERSION__ + ", flags `" + build_flags() +
         "`, implementation optimized (bit-identical to reference/, tests/crosscheck)";
}

// Writes report.md, summary.json, trials.csv and the figure data into `dir`.
void write_report(const Experiment& e, const fs::path& dir, const std::map<std::string, json>& done) {
  const auto cal = summarize_calibration(e, done);
  bool collapsed = false;
  const int chosen = choose_candidate(e, cal, &collapsed);
  std::ostringstream md;
  json summary = {{"experiment", e.name}, {"trials", e.trials}, {"chosen_candidate", chosen}, {"candidate", e.candidates[chosen]},
                  {"weights_collapse_everywhere", collapsed}, {"rows", json::array()}};
  md << "# " << e.title << "\n\n";
  md << "Generated by `mppi-jump reproduce` from the per-trial records beside this file (`trials.jsonl`); every "
        "number below is recomputed from them by `tests/reproduce/check_report.py`.\n\n";
  md << "- Experiment `" << e.name << "`: system " << e.system << ", " << e.trials << " trials per row and controller, "
     << "seed " << e.seed << " (trial t: the true system's streams are keyed by (seed, t), the same for every row "
     << "and controller, so rows and controllers face common disturbances; the sampler's seed is "
     << "the seed itself for t = 0, splitmix64(splitmix64(seed) + t) after).\n";
  md << "- Success rule: ";
  if (e.success_rule == "cartpole_balance")
    md << "balanced (within " << e.balance.balance_angle << " rad of upright for " << e.balance.hold_time
       << " s), never afterwards beyond " << fmt("%.3g", e.balance.loss_angle) << " rad (the pole fell: the paper's "
       << "failure after a noise spike), and within " << e.balance.balance_angle << " rad through the final "
       << e.balance.final_window << " s.\n";
  else
    md << "no crash; a crash is the vehicle below the floor (z < 0) at any step or a state that left the finite "
          "numbers (the paper counts crash runs). The distance to the target at the end is not part of it.\n";
  md << "- Build: " << provenance_line() << ".\n";
  md << "- Machine, threads and wall time: `provenance.json` (kept out of this file so that a resumed or "
        "sharded run writes it byte for byte).\n\n";

  // Calibration.
  md << "## Calibration\n\n";
  md << "The paper does not state " << "these settings; candidates were run on calibration seed "
     << e.calibration_seed << " (" << e.calibration_trials << " trials each, row \"" << e.rows[e.calibration_row].label
     << "\"), which the reported trials never use. Rule: " << e.source["calibration"].value("rule", std::string()) << "\n\n";
  md << "| # | candidate | new successes | old successes | median ESS new | median ESS old | |\n|---|---|---|---|---|---|---|\n";
  json cal_json = json::array();
  for (std::size_t k = 0; k < cal.size(); ++k) {
    md << "| " << k << " | `" << e.candidates[k].dump() << "` | " << cal[k].successes.at("new") << "/"
       << e.calibration_trials << " | " << cal[k].successes.at("old") << "/" << e.calibration_trials << " | "
       << fmt("%.3g%%", 100 * cal[k].ess_fraction.at("new")) << " | " << fmt("%.3g%%", 100 * cal[k].ess_fraction.at("old"))
       << " | " << (static_cast<int>(k) == chosen ? "**chosen**" : "") << " |\n";
    cal_json.push_back({{"candidate", e.candidates[k]}, {"successes", cal[k].successes},
                        {"median_ess_fraction", cal[k].ess_fraction}});
  }
  summary["calibration"] = cal_json;
  md << "\nESS is the effective sample size 1/Σw² of an iteration as a share of M: the median over an episode's "
        "iterations, then the median over the trials.";
  if (collapsed)
    md << " **No candidate reaches " << fmt("%.0f%%", 100 * e.min_ess_fraction)
       << " for both controllers: the weights collapse onto a few samples in every candidate.**";
  md << "\n\n";

  // Results.
  md << "## Results\n\n";
  md << "Success counts with 95 % Wilson intervals; McNemar: the exact two-sided test of each controller against old "
        "on the paired trials (b = only it succeeded, c = only old did).\n\n";
  md << "| row | paper new | paper old |";
  for (const auto& c : e.controllers) md << " " << c.name << " |";
  for (const auto& c : e.controllers)
    if (c.name != "old") md << " " << c.name << " vs old: b, c, p |";
  md << " median ESS (% of M) new / old |\n|---|---|---|";
  for (std::size_t i = 0; i < e.controllers.size() * 2; ++i) md << "---|";
  md << "\n";
  std::vector<std::map<std::string, Cell>> cells(e.rows.size());
  for (std::size_t r = 0; r < e.rows.size(); ++r) {
    const ExperimentRow& row = e.rows[r];
    json row_json = {{"label", row.label}, {"paper", row.paper}, {"controllers", json::object()}};
    auto paper = [&](const char* n) {
      return row.paper.is_object() && row.paper.contains(n) ? fmt("%.0f%%", row.paper[n].get<double>()) : std::string("–");
    };
    md << "| " << row.label << " | " << paper("new") << " | " << paper("old") << " |";
    for (const auto& c : e.controllers) {
      const Cell cell = cell_of(e, done, static_cast<int>(r), c.name);
      cells[r][c.name] = cell;
      const auto ci = wilson_interval(cell.successes, cell.trials);
      md << " " << cell.successes << "/" << cell.trials << " [" << fmt("%.2f", ci.first) << ", " << fmt("%.2f", ci.second)
         << "] |";
      row_json["controllers"][c.name] = {{"successes", cell.successes}, {"trials", cell.trials},
                                         {"wilson95", {ci.first, ci.second}}, {"mean_running_cost", cell.mean_cost},
                                         {"ess_percent", {cell.ess_p10, cell.ess_median, cell.ess_p90}},
                                         {"mean_true_jumps", cell.mean_jumps}, {"nonfinite_samples", cell.nonfinite},
                                         {"task_successes", cell.task_successes},
                                         {"aborted", cell.aborted}};
    }
    for (const auto& c : e.controllers) {
      if (c.name == "old") continue;
      const Pairing p = pair_with_old(e, done, static_cast<int>(r), c.name);
      md << " " << p.only_first << ", " << p.only_old << ", " << fmt("%.3g", p.p) << " |";
      row_json["controllers"][c.name]["mcnemar_vs_old"] = {{"b", p.only_first}, {"c", p.only_old}, {"p", p.p}};
    }
    md << " " << fmt("%.3g", cells[r]["new"].ess_median) << " / " << fmt("%.3g", cells[r]["old"].ess_median) << " |\n";
    summary["rows"].push_back(row_json);
  }

  md << "\n### Effective sample size per row and controller\n\n"
        "10th percentile, median and 90th percentile over the trials of each episode's median ESS, in % of M.\n\n"
        "";
  // A table of one cell per row and controller.
  auto per_row_table = [&](const std::function<std::string(const Cell&)>& cell_text) {
    md << "| row |";
    for (const auto& c : e.controllers) md << " " << c.name << " |";
    md << "\n|---|";
    for (std::size_t i = 0; i < e.controllers.size(); ++i) md << "---|";
    md << "\n";
    for (std::size_t r = 0; r < e.rows.size(); ++r) {
      md << "| " << e.rows[r].label << " |";
      for (const auto& c : e.controllers) md << " " << cell_text(cells[r][c.name]) << " |";
      md << "\n";
    }
  };
  per_row_table([&](const Cell& cell) {
    return fmt("%.3g", cell.ess_p10) + " / " + fmt("%.3g", cell.ess_median) + " / " + fmt("%.3g", cell.ess_p90);
  });

  md << "\n### The system's own task rule\n\nSuccesses under `" << e.system
     << "`'s evaluate_task (cart pole: upright through the final second; quadrotor: no crash and within 1 m of the "
        "target at the end), beside the table's rule above.\n\n";
  per_row_table([&](const Cell& cell) { return std::to_string(cell.task_successes) + "/" + std::to_string(e.trials); });

  // Findings of the paper, checked.
  md << "\n## The paper's findings, checked\n\n";
  json verdicts = json::array();
  auto verdict = [&](const std::string& finding, bool confirmed, const std::string& evidence) {
    md << "- **" << finding << "**: " << (confirmed ? "confirmed" : "not confirmed") << ". " << evidence << "\n";
    verdicts.push_back({{"finding", finding}, {"confirmed", confirmed}, {"evidence", evidence}});
  };
  {
    int ge = 0, better = 0, worse = 0;
    for (std::size_t r = 0; r < e.rows.size(); ++r) {
      ge += cells[r]["new"].successes >= cells[r]["old"].successes;
      const Pairing p = pair_with_old(e, done, static_cast<int>(r), "new");
      better += p.p < 0.05 && p.only_first > p.only_old;
      worse += p.p < 0.05 && p.only_old > p.only_first;
    }
    verdict("New MPPI succeeds at least as often as old in every row", ge == static_cast<int>(e.rows.size()),
            "new >= old in " + std::to_string(ge) + " of " + std::to_string(e.rows.size()) +
                " rows; McNemar p < 0.05 in favour of new in " + std::to_string(better) + ", of old in " +
                std::to_string(worse) + ".");
  }
  // Monotone trends: group the rows by every setting but the one that varies.
  auto paper_of = [&](std::size_t r, const std::string& name) {
    const json& p = e.rows[r].paper;
    return p.is_object() && p.contains(name) && p[name].is_number() ? p[name].get<double>() : -1.0;
  };
  // A controller the paper reports at 100 % in every row: that is its finding.
  for (const std::string name : {"new", "old"}) {
    bool perfect = true;
    int rows_perfect = 0;
    for (std::size_t r = 0; r < e.rows.size(); ++r) {
      perfect &= paper_of(r, name) == 100.0;
      rows_perfect += cells[r][name].successes == cells[r][name].trials;
    }
    if (perfect)
      verdict(name + " MPPI succeeds in every trial of every row (the paper: 100 % throughout)",
              rows_perfect == static_cast<int>(e.rows.size()),
              "every trial succeeded in " + std::to_string(rows_perfect) + " of " + std::to_string(e.rows.size()) + " rows.");
  }
  auto trend = [&](const std::string& key, const std::string& other, const std::string& text) {
    // Whether the paper's rows of a group show fewer successes at larger values of `key`.
    auto paper_shows_trend = [&](const std::string& name) {
      std::map<std::pair<double, double>, std::vector<std::pair<double, double>>> g;
      for (std::size_t r = 0; r < e.rows.size(); ++r)
        g[{setting_number(e, e.rows[r], other), setting_number(e, e.rows[r], "samples")}].push_back(
            {setting_number(e, e.rows[r], key), paper_of(r, name)});
      bool shows = false;
      for (auto& [k, m] : g) {
        if (m.size() < 2) continue;
        std::sort(m.begin(), m.end());
        shows |= m.back().second >= 0 && m.back().second < m.front().second;
      }
      return shows;
    };
    std::map<std::pair<double, double>, std::vector<std::pair<double, int>>> groups;
    for (std::size_t r = 0; r < e.rows.size(); ++r)
      groups[{setting_number(e, e.rows[r], other), setting_number(e, e.rows[r], "samples")}].push_back(
          {setting_number(e, e.rows[r], key), static_cast<int>(r)});
    for (const std::string name : {"old", "new"}) {
      bool any = false, monotone = true;
      std::string evidence;
      for (auto& [g, members] : groups) {
        if (members.size() < 2) continue;
        any = true;
        std::sort(members.begin(), members.end());
        evidence += "at " + other + " " + fmt("%g", g.first) + ", M " + fmt("%g", g.second) + ": failures";
        int last = -1, first = -1;
        for (const auto& [v, r] : members) {
          const int failures = cells[r][name].trials - cells[r][name].successes;
          evidence += " " + std::to_string(failures) + " (" + key + " " + fmt("%g", v) + ")";
          monotone &= failures >= last;
          if (first < 0) first = failures;
          last = failures;
        }
        monotone &= last > first;
        evidence += "; ";
      }
      // Stated only where the paper's own numbers show the trend for this controller.
      if (any && paper_shows_trend(name))
        verdict(name + " MPPI fails more often as " + text + " grows", monotone,
                evidence + "confirmed means never fewer failures at a larger value, and more at the largest than at the smallest.");
    }
  };
  trend("sigma_j", "nu", "the jump amplitude Σ_J");
  trend("nu", "sigma_j", "the jump rate ν");

  // Figures 2-6: bands and total variance of the rows that kept trajectories.
  bool any_traj = false;
  std::ostringstream bands_csv, tv_csv;
  bands_csv << "row,label,samples,controller,state,t,mean,lower,upper\n";
  tv_csv << "row,label,samples,sigma_j,nu,controller,total_variance\n";
  std::map<std::string, double> tv;
  std::string excluded_note;
  for (std::size_t r = 0; r < e.rows.size(); ++r) {
    if (!e.rows[r].trajectories) continue;
    any_traj = true;
    for (const auto& c : e.controllers) {
      const Bands b = bands_of(e, dir, static_cast<int>(r), c.name);
      const double samples = setting_number(e, e.rows[r], "samples");
      for (std::size_t i = 0; i < b.names.size(); ++i)
        for (std::size_t t = 0; t < b.time.size(); ++t) {
          const double m = b.mean(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(t));
          const double h = 1.959963984540054 * b.sd(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(t));
          bands_csv << r << ",\"" << e.rows[r].label << "\"," << samples << ',' << c.name << ',' << b.names[i] << ','
                    << fmt("%.6g", b.time[t]) << ',' << fmt("%.9g", m) << ',' << fmt("%.9g", m - h) << ','
                    << fmt("%.9g", m + h) << '\n';
        }
      tv_csv << r << ",\"" << e.rows[r].label << "\"," << samples << ',' << setting_number(e, e.rows[r], "sigma_j") << ','
             << setting_number(e, e.rows[r], "nu") << ',' << c.name << ',' << fmt("%.9g", b.total_variance) << '\n';
      tv[std::to_string(r) + "/" + c.name] = b.total_variance;
      summary["rows"][r]["controllers"][c.name]["total_variance"] = b.total_variance;
      summary["rows"][r]["controllers"][c.name]["variance_trials"] = {{"used", b.used}, {"excluded_aborted", b.excluded}};
      if (b.excluded) excluded_note += e.rows[r].label + " " + c.name + ": " + std::to_string(b.excluded) + "; ";
    }
  }
  if (any_traj) {
    write_file_atomically((dir / "bands.csv").string(), [&](std::ostream& out) { out << bands_csv.str(); });
    write_file_atomically((dir / "total_variance.csv").string(), [&](std::ostream& out) { out << tv_csv.str(); });
    // More samples, lower variance (Fig. 6): pairs of kept rows that differ only in M.
    md << "\n### Total variance (Fig. 6)\n\nΣ over states and kept time points (every " << e.trajectory_stride
       << " steps) of the variance over trials; trials whose episode aborted (a non-finite state) are left out"
       << (excluded_note.empty() ? std::string(" (none was)") : " (" + excluded_note + ")") << ".\n\n| row | M |";
    for (const auto& c : e.controllers) md << " " << c.name << " |";
    md << "\n|---|---|";
    for (std::size_t i = 0; i < e.controllers.size(); ++i) md << "---|";
    md << "\n";
    for (std::size_t r = 0; r < e.rows.size(); ++r) {
      if (!e.rows[r].trajectories) continue;
      md << "| " << e.rows[r].label << " | " << setting_number(e, e.rows[r], "samples") << " |";
      for (const auto& c : e.controllers) md << " " << fmt("%.4g", tv[std::to_string(r) + "/" + c.name]) << " |";
      md << "\n";
    }
    md << "\n";
    // Section VI.B's findings on the spread (Figs. 2-3 and 6), over the kept rows: low and high
    // Σ_J are the smallest and largest kept, small and large M likewise.
    double lo_j = 1e300, hi_j = -1e300, lo_m = 1e300, hi_m = -1e300;
    for (std::size_t r = 0; r < e.rows.size(); ++r) {
      if (!e.rows[r].trajectories) continue;
      lo_j = std::min(lo_j, setting_number(e, e.rows[r], "sigma_j"));
      hi_j = std::max(hi_j, setting_number(e, e.rows[r], "sigma_j"));
      lo_m = std::min(lo_m, setting_number(e, e.rows[r], "samples"));
      hi_m = std::max(hi_m, setting_number(e, e.rows[r], "samples"));
    }
    auto kept_row = [&](double sj, double m) {
      for (std::size_t r = 0; r < e.rows.size(); ++r)
        if (e.rows[r].trajectories && setting_number(e, e.rows[r], "sigma_j") == sj &&
            setting_number(e, e.rows[r], "samples") == m)
          return static_cast<int>(r);
      return -1;
    };
    auto tv_of = [&](int r, const char* name) { return tv[std::to_string(r) + "/" + name]; };
    if (lo_j < hi_j) {
      std::string ev;
      bool all = true;
      for (double m : {lo_m, hi_m}) {
        const int r = kept_row(lo_j, m);
        if (r < 0 || (m == hi_m && lo_m == hi_m)) continue;
        all &= tv_of(r, "old") < tv_of(r, "new");
        ev += e.rows[r].label + ": old " + fmt("%.4g", tv_of(r, "old")) + ", new " + fmt("%.4g", tv_of(r, "new")) + "; ";
      }
      if (!ev.empty()) verdict("At low jump amplitude old MPPI has (slightly) lower total variance than new (Fig. 6)", all, ev);
      const int high_small = kept_row(hi_j, lo_m);
      if (high_small >= 0)
        verdict("At high jump amplitude old MPPI's trajectories spread more than new's (Figs. 2-3)",
                tv_of(high_small, "old") > tv_of(high_small, "new"),
                e.rows[high_small].label + ": old " + fmt("%.4g", tv_of(high_small, "old")) + ", new " +
                    fmt("%.4g", tv_of(high_small, "new")) + ".");
      const int high_large = kept_row(hi_j, hi_m);
      if (high_small >= 0 && high_large >= 0 && high_large != high_small) {
        const double d_small = std::abs(tv_of(high_small, "old") - tv_of(high_small, "new"));
        const double d_large = std::abs(tv_of(high_large, "old") - tv_of(high_large, "new"));
        verdict("At high jump amplitude more samples reduce the difference in total variance (Fig. 6)", d_large < d_small,
                "|old − new| " + fmt("%.4g", d_small) + " at M " + fmt("%g", lo_m) + ", " + fmt("%.4g", d_large) +
                    " at M " + fmt("%g", hi_m) + ".");
      }
    }
    for (const std::string name : {"new", "old"}) {
      int pairs = 0, lower = 0;
      std::string evidence;
      for (std::size_t a = 0; a < e.rows.size(); ++a)
        for (std::size_t b = 0; b < e.rows.size(); ++b) {
          if (!e.rows[a].trajectories || !e.rows[b].trajectories) continue;
          if (setting_number(e, e.rows[a], "sigma_j") != setting_number(e, e.rows[b], "sigma_j") ||
              setting_number(e, e.rows[a], "nu") != setting_number(e, e.rows[b], "nu") ||
              !(setting_number(e, e.rows[a], "samples") < setting_number(e, e.rows[b], "samples")))
            continue;
          ++pairs;
          const double va = tv[std::to_string(a) + "/" + name], vb = tv[std::to_string(b) + "/" + name];
          lower += vb < va;
          evidence += e.rows[a].label + " → " + e.rows[b].label + ": " + fmt("%.4g", va) + " → " + fmt("%.4g", vb) + "; ";
        }
      if (pairs) verdict(name + " MPPI: more samples lower the total variance", lower == pairs, evidence);
    }
  }
  summary["verdicts"] = verdicts;

  md << "\n## Settings of every trial\n\nThe chosen candidate merged into the experiment's settings (then each row's and "
        "controller's own):\n\n```json\n"
     << to_json(trial_config(e, e.candidates[chosen], e.rows[0], controller_named(e, "new"), e.seed)).dump(1)
     << "\n```\n\nRows and controllers as in the experiment file:\n\n```json\n"
     << json({{"rows", e.source["rows"]}, {"controllers", e.source["controllers"]}}).dump(1) << "\n```\n";

  write_file_atomically((dir / "summary.json").string(), [&](std::ostream& out) { out << summary.dump(1) << '\n'; });
  write_file_atomically((dir / "trials.csv").string(), [&](std::ostream& out) {
    out << "row,label,controller,trial,success,outcome,running_cost,true_jumps,ess_median,samples,aborted\n";
    for (const json* r : canonical(e, done, false)) {
      const int row = (*r)["row"];
      out << row << ",\"" << e.rows[row].label << "\"," << (*r)["controller"].get<std::string>() << ','
          << (*r)["trial"].get<int>() << ',' << int((*r)["success"].get<bool>()) << ",\""
          << (*r)["outcome"].get<std::string>() << "\"," << (*r)["running_cost"].dump() << ',' << (*r)["true_jumps"].dump()
          << ',' << (*r)["ess_median"].dump() << ',' << (*r)["samples"].dump() << ',' << int((*r)["aborted"].get<bool>())
          << '\n';
    }
  });

  // Figure 1: one trial of the chosen row where old fails and new does not, rerun in full
  // (each trial is a pure function of its key, so the rerun is that trial bit for bit).
  if (e.figure1_row >= 0) {
    const int r = e.figure1_row;
    int pick = -1;
    std::string why;
    for (int t = 0; t < e.trials && pick < 0; ++t)
      if (!done.at(job_key(false, r, "old", t))["success"].get<bool>() && done.at(job_key(false, r, "new", t))["success"].get<bool>())
        pick = t, why = "the first trial where old failed and new succeeded";
    for (int t = 0; t < e.trials && pick < 0; ++t)
      if (!done.at(job_key(false, r, "old", t))["success"].get<bool>()) pick = t, why = "the first trial where old failed";
    if (pick < 0) pick = 0, why = "old never failed in this row; trial 0";
    const auto system = make_system(e.system);
    for (const std::string name : {"new", "old"}) {
      const Trial t = run_trial(e, *system, e.candidates[chosen], e.rows[r], controller_named(e, name), pick, e.seed);
      if (t.record["success"] != done.at(job_key(false, r, name, pick))["success"] ||
          t.record["running_cost"] != done.at(job_key(false, r, name, pick))["running_cost"])
        throw NumericalError("figure 1: rerunning trial " + std::to_string(pick) + " did not give its recorded result");
      const Config c = trial_config(e, e.candidates[chosen], e.rows[r], controller_named(e, name), e.seed);
      write_file_atomically((dir / ("figure1_" + name + ".csv")).string(),
                            [&](std::ostream& out) { write_episode_csv(out, *system, t.episode, c.dt); });
    }
    md << "\n## Figure 1\n\nRow \"" << e.rows[r].label << "\", trial " << pick << " (" << why << "): new — "
       << done.at(job_key(false, r, "new", pick))["outcome"].get<std::string>() << "; old — "
       << done.at(job_key(false, r, "old", pick))["outcome"].get<std::string>() << ".\n";
    summary["figure1"] = {{"row", r}, {"trial", pick}, {"why", why}};
    write_file_atomically((dir / "summary.json").string(), [&](std::ostream& out) { out << summary.dump(1) << '\n'; });
  }
  write_file_atomically((dir / "report.md").string(), [&](std::ostream& out) { out << md.str(); });
}

void write_provenance(const fs::path& dir, const std::vector<fs::path>& sources) {
  double seconds = 0;
  long trials = 0;
  std::set<int> threads;
  std::set<std::string> commits;
  for (const auto& s : sources)
    for (const json& r : read_records(s / "timing.jsonl", false, timing_has_schema)) {
      seconds += r.at("seconds").get<double>();
      ++trials;
      threads.insert(r.at("threads").get<int>());
      commits.insert(r.contains("commit") && r["commit"].is_string() ? r["commit"].get<std::string>() : "unknown");
    }
  json p = provenance();
  p.update({{"threads_used", std::vector<int>(threads.begin(), threads.end())},
            {"commits_that_ran_trials", std::vector<std::string>(commits.begin(), commits.end())},
                  {"episodes_timed", trials},
                  {"episode_seconds_total", seconds},
            {"note", "episode_seconds_total sums the wall time of every episode run (reruns after an "
                     "interruption included), over every shard merged; the machine fields describe the "
                     "process that wrote this file"}});
  write_file_atomically((dir / "provenance.json").string(), [&](std::ostream& out) { out << p.dump(1) << '\n'; });
}

// scripts/figures.py: installed as <prefix>/share/mppi_jump/figures.py beside <prefix>/bin/mppi-jump;
// in a build tree, the source tree's copy.
std::string figure_script() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "mppi_jump" / "figures.py";
    if (fs::exists(installed, ec)) return installed.string();
  }
  return std::string(source_dir()) + "/scripts/figures.py";
}

void draw_figures(const fs::path& out) {
  const std::string script = figure_script();
  if (!fs::exists(script)) throw InvalidSetting("figures", "the figure script '" + script + "' is missing");
  const std::string cmd = "/usr/bin/python3 '" + script + "' '" + out.string() + "'";
  const int status = std::system(cmd.c_str());
  if (status != 0)
    throw InvalidSetting("figures", "drawing failed (" + cmd + "); the data are saved, rerun `mppi-jump reproduce "
                                    "figures --out " + out.string() + "` once python3-matplotlib is installed");
}

// The trial count of merged records: one more than the largest trial index present.
int shipped_or_recorded_trials(const std::map<std::string, json>& done) {
  int k = 0;
  for (const auto& [key, r] : done)
    if (r["phase"] == "table") k = std::max(k, r["trial"].get<int>() + 1);
  return std::max(k, 1);
}

Experiment load_experiment(const ReproduceOptions& o, const std::string& target) {
  json j;
  if (!o.experiment_file.empty()) {
    require_readable_file("experiment", o.experiment_file);
    require_size_at_most("experiment", o.experiment_file, kSettingsFileLimit, "an experiment file");
    std::ifstream in(o.experiment_file);
    if (!in) throw InvalidSetting("experiment", "cannot read '" + o.experiment_file + "'");
    try {
      j = json::parse(in);
    } catch (const std::exception& err) {
      throw InvalidSetting("experiment", "'" + o.experiment_file + "' is not valid JSON: " + shorten_echoes(err.what()));
    }
  } else {
    j = shipped_experiment(target);
  }
  if (o.trials > 0) j["trials"] = o.trials;
  return parse_experiment(j);
}

}  // namespace

int run_reproduce(const ReproduceOptions& o) {
  if (o.targets.empty()) throw InvalidSetting("target", "name table1, table2, figures, all or merge");
  if (o.trials < 0 || o.trials > 1000000) throw InvalidSetting("trials", "must be in 1..1000000");
  const Shard shard = parse_shard(o.shard);
  const fs::path out = o.out;
  Progress progress;
  progress.tty = ::isatty(STDERR_FILENO);

  std::vector<std::string> tables;
  bool figures = false, merge = false;
  for (const auto& t : o.targets) {
    if (t == "table1" || t == "table2") tables.push_back(t);
    else if (t == "all") tables = {"table1", "table2"}, figures = true;
    else if (t == "figures") figures = true;
    else if (t == "merge") merge = true;
    else throw InvalidSetting("target", "must be table1, table2, figures, all or merge (got " + quote_input(t) + ")");
  }
  if (!o.experiment_file.empty()) {
    if (tables.size() > 1 || figures) throw InvalidSetting("experiment", "runs one experiment: give one target, table1");
    if (tables.empty() && !merge) tables = {"table1"};
  }
  if (merge) {
    if (o.merge_from.empty()) throw InvalidSetting("from", "merge needs the shard folders (--from DIR, repeated)");
    if (shard.count > 1) throw InvalidSetting("shard", "merge joins shards; it is not one");
    // Every experiment any shard holds.
    std::set<std::string> names;
    for (const auto& s : o.merge_from) {
      if (!fs::is_directory(s)) throw InvalidSetting("from", "'" + s + "' is not a folder");
      for (const auto& d : fs::directory_iterator(s))
        if (fs::exists(d.path() / "manifest.json")) names.insert(d.path().filename().string());
    }
    if (names.empty()) throw InvalidSetting("from", "no experiment folders (with manifest.json) in the given folders");
    for (const auto& name : names) {
      json experiment;
      int count = 0;
      std::set<int> seen;
      Folder merged;
      std::vector<fs::path> sources;
      for (const auto& s : o.merge_from) {
        const fs::path d = fs::path(s) / name;
        if (!fs::exists(d / "manifest.json")) continue;
        json m;
        try {
          m = json::parse(read_text(d / "manifest.json"));
        } catch (const json::exception&) {
          throw InvalidSetting("from", "'" + (d / "manifest.json").string() + "' is corrupted");
        }
        if (!m.is_object() || !m.contains("experiment") || !m["experiment"].is_object() ||
            (m.contains("shard") && !m["shard"].is_string()))
          throw InvalidSetting("from", "'" + (d / "manifest.json").string() + "' is not a manifest of this version");
        if (experiment.is_null()) experiment = m["experiment"];
        if (m["experiment"] != experiment) throw InvalidSetting("from", "'" + d.string() + "' ran another experiment");
        const Shard sh = parse_shard(m.contains("shard") ? m["shard"].get<std::string>() : std::string());
        if (count && sh.count != count) throw InvalidSetting("from", "'" + d.string() + "' is from another split");
        count = sh.count;
        if (!seen.insert(sh.index).second) throw InvalidSetting("from", "shard " + std::to_string(sh.index) + " given twice");
        sources.push_back(d);
        for (auto& [k, r] : load_folder(d, false).done) {
          auto it = merged.done.find(k);
          if (it != merged.done.end() && it->second != r)
            throw InvalidSetting("from", "'" + d.string() + "' disagrees with another shard on " + k);
          merged.done[k] = r;
        }
      }
      if (static_cast<int>(seen.size()) != count)
        throw InvalidSetting("from", name + ": " + std::to_string(seen.size()) + " of " + std::to_string(count) +
                                         " shards given");
      json with_trials = experiment;
      with_trials["trials"] = o.trials > 0 ? o.trials : shipped_or_recorded_trials(merged.done);
      const Experiment e = parse_experiment(with_trials);
      if (!complete(e, merged.done))
        throw InvalidSetting("from", name + ": the shards do not hold every trial of " + std::to_string(e.trials) +
                                         " (rerun them, they resume, or give --trials) and merge again");
      const fs::path dest = out / name;
      claim_folder(dest, manifest_of(e, {}));
      merged.dir = dest;
      rewrite_canonically(e, merged);  // every record, as one process would hold them
      for (const auto& s : sources)
        if (fs::exists(s / "trajectories")) {
          fs::create_directories(dest / "trajectories");
          fs::copy(s / "trajectories", dest / "trajectories",
                   fs::copy_options::overwrite_existing | fs::copy_options::recursive);
        }
      write_report(e, dest, merged.done);
      write_provenance(dest, sources);
      progress.line("[" + name + "] merged " + std::to_string(count) + " shards into " + dest.string());
    }
    if (o.draw && names.count("table1") && names.count("table2")) draw_figures(out);
    return 0;
  }

  // Check everything before any work: experiments, folders.
  std::vector<Experiment> experiments;
  for (const auto& t : tables) experiments.push_back(load_experiment(o, t));
  for (const auto& e : experiments) claim_folder(out / e.name, manifest_of(e, shard));
  for (const auto& e : experiments) {
    Folder folder = load_folder(out / e.name, true);
    progress.label = e.name;
    progress.total = count_jobs(e, folder, shard);
    progress.done = 0;
    progress.ran = 0;
    progress.start = std::chrono::steady_clock::now();
    if (progress.total == 0) progress.line("[" + e.name + "] all trials already in " + (out / e.name).string());
    run_jobs(e, folder, true, 0, shard, progress);
    bool collapsed = false;
    const int chosen = choose_candidate(e, summarize_calibration(e, folder.done), &collapsed);
    progress.line("[" + e.name + "] calibration chose candidate " + std::to_string(chosen) + " " +
                  e.candidates[chosen].dump() + (collapsed ? " (weights collapse in every candidate)" : ""));
    run_jobs(e, folder, false, chosen, shard, progress);
    // Appends follow the job order of this invocation; a folder grown from fewer trials holds
    // them in another order. Rewritten in canonical order, the file is what one run would write.
    rewrite_canonically(e, folder);
    if (shard.count == 1) {
      write_report(e, out / e.name, folder.done);
      write_provenance(out / e.name, {out / e.name});
      progress.line("[" + e.name + "] wrote " + (out / e.name / "report.md").string());
    } else {
      progress.line("[" + e.name + "] shard " + o.shard + " finished; join the shards with `mppi-jump reproduce merge`");
    }
  }
  if (figures && shard.count == 1) {
    for (const char* name : {"table1", "table2"})
      if (!fs::exists(out / name / "report.md"))
        throw InvalidSetting("figures", "'" + (out / name / "report.md").string() +
                                            "' is missing: run `mppi-jump reproduce table1 table2` (or all) first");
    if (o.draw) draw_figures(out);
  }
  return 0;
}

}  // namespace mppi_jump::experiment
