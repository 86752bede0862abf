#include "mppi_jump/experiment/results_folder.hpp"

#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>

#include "mppi_jump/engine/files.hpp"
#include "mppi_jump/engine/provenance.hpp"
#include "mppi_jump/experiment/calibration.hpp"
#include "mppi_jump/experiment/records.hpp"
#include "mppi_jump/validation.hpp"

namespace mppi_jump::experiment {

using namespace mppi_jump::engine;

namespace fs = std::filesystem;
using nlohmann::json;


json manifest_of(const Experiment& e, const Shard& shard) {
  json experiment = e.source;
  experiment.erase("trials");
  json m = {{"format", 1}, {"experiment", experiment}};
  if (shard.count > 1) m["shard"] = std::to_string(shard.index) + "/" + std::to_string(shard.count);
  return m;
}

bool extends_run(const json& previous, const json& manifest) {
  if (!previous.contains("experiment") || !previous["experiment"].is_object()) return false;
  json before = previous["experiment"], after = manifest["experiment"];
  if (!before.contains("controllers") || !before["controllers"].is_array()) return false;
  // What no record depends on: the title and notes, and a kept controller's baseline (it pairs
  // records in the report).
  auto without_baseline = [](json c) {
    if (c.is_object()) c.erase("baseline");
    return c;
  };
  const json& old_list = before["controllers"];
  const json& new_list = after["controllers"];
  if (new_list.size() < old_list.size()) return false;
  for (std::size_t i = 0; i < old_list.size(); ++i)
    if (without_baseline(old_list[i]) != without_baseline(new_list[i])) return false;
  for (const char* k : {"controllers", "title", "notes"}) before.erase(k), after.erase(k);
  json p = previous, m = manifest;
  p.erase("experiment");
  m.erase("experiment");
  return before == after && p == m;
}

void claim_folder(const fs::path& dir, const json& manifest) {
  require_writable_folder("out", dir.string());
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
    if (previous != manifest && extends_run(previous, manifest)) {
      // Grown by controllers (or retitled): a trial's world noise is keyed by (seed, trial), never
      // by the controller list, and calibration runs new and old only, so every record kept stays valid.
      write_file_atomically(p.string(), [&](std::ostream& out) { out << manifest.dump(2) << '\n'; });
      return;
    }
    if (previous != manifest)
      throw InvalidSetting("out", "'" + dir.string() + "' holds a run with other arguments (the experiment or "
                                  "--shard differ); use another --out, or the same arguments to resume (an experiment that only "
                                  "appends controllers, or changes the title, notes or baselines, grows it)");
    return;
  }
  write_file_atomically(p.string(), [&](std::ostream& out) { out << manifest.dump(2) << '\n'; });
}

std::vector<json> calibration_to_import(const Experiment& e, const fs::path& dir, const fs::path& source) {
  const fs::path m = source / "manifest.json";
  if (!fs::exists(m))
    throw InvalidSetting("calibration-from", "'" + source.string() + "' holds no run of " + e.name + " (no manifest.json)");
  json previous;
  try {
    previous = json::parse(read_text(m));
  } catch (const json::exception&) {
    throw InvalidSetting("calibration-from", "'" + m.string() + "' is corrupted");
  }
  // The calibration is the same whatever the shard, and whatever controllers the table adds.
  json theirs = previous, ours = manifest_of(e, {});
  if (theirs.is_object()) theirs.erase("shard");
  if (theirs != ours && !extends_run(theirs, ours) && !extends_run(ours, theirs))
    throw InvalidSetting("calibration-from", "'" + source.string() + "' ran another experiment than " + e.name +
                                                 " (its manifest.json differs); calibrate this one there first");
  const Folder from = load_folder(source, false);
  const Folder here = load_folder(dir, false);
  const auto [units, trials, names] = phase_of(e, true);
  std::vector<json> copy;
  long missing = 0;
  for (int t = 0; t < trials; ++t)
    for (int k = 0; k < units; ++k)
      for (const auto& n : names) {
        const std::string key = job_key(true, k, n, t);
        auto it = from.done.find(key);
        if (it == from.done.end()) {
          ++missing;
          continue;
        }
        auto mine = here.done.find(key);
        if (mine != here.done.end() && mine->second != it->second)
          throw InvalidSetting("calibration-from", "'" + source.string() + "' disagrees with '" + dir.string() + "' on " + key);
        if (mine == here.done.end()) copy.push_back(it->second);
      }
  if (missing > 0)
    throw InvalidSetting("calibration-from", "'" + source.string() + "' lacks " + std::to_string(missing) + " of " +
                                                 std::to_string(static_cast<long>(units) * trials * names.size()) +
                                                 " calibration episodes; finish it first (rerun its command, it resumes)");
  return copy;
}

Manifest parse_manifest(const std::string& text, const std::string& path) {
  json m;
  try {
    m = json::parse(text);
  } catch (const json::exception&) {
    throw InvalidSetting("from", "'" + path + "' is corrupted");
  }
  if (!m.is_object() || !m.contains("experiment") || !m["experiment"].is_object() ||
      (m.contains("shard") && !m["shard"].is_string()))
    throw InvalidSetting("from", "'" + path + "' is not a manifest of this version");
  return {m["experiment"], m.contains("shard") ? m["shard"].get<std::string>() : std::string()};
}

Folder load_folder(const fs::path& dir, bool repair) {
  Folder f;
  f.dir = dir;
  for (const char* file : {"calibration.jsonl", "trials.jsonl"})
    for (auto& r : read_records(dir / file, repair)) f.done[r.at("key").get<std::string>()] = r;
  if (repair) (void)read_records(dir / "timing.jsonl", true, timing_has_schema);  // cut an interrupted append
  return f;
}

Phase phase_of(const Experiment& e, bool calibration) {
  Phase p{calibration ? calibration_units(e) : static_cast<int>(e.rows.size()),
          calibration ? e.calibration_trials : e.trials, {}};
  if (calibration)
    p.names = calibrated_controllers();
  else
    for (const auto& c : e.controllers) p.names.push_back(c.name);
  return p;
}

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

void rewrite_canonically(const Experiment& e, const Folder& f) {
  Experiment all = e;
  all.trials = recorded_trials(f.done);
  for (const bool cal : {true, false}) {
    const fs::path p = f.dir / (cal ? "calibration.jsonl" : "trials.jsonl");
    std::string text;
    for (const json* r : canonical(all, f.done, cal)) text += r->dump() + "\n";
    if (fs::exists(p) && read_text(p) == text) continue;
    write_file_atomically(p.string(), [&](std::ostream& os) { os << text; });
  }
}

bool complete(const Experiment& e, const std::map<std::string, json>& done) {
  return canonical(e, done, true).size() ==
             static_cast<std::size_t>(calibration_units(e)) * calibrated_controllers().size() * e.calibration_trials &&
         canonical(e, done, false).size() == e.rows.size() * e.controllers.size() * e.trials;
}

int recorded_trials(const std::map<std::string, json>& done) {
  int k = 0;
  for (const auto& [key, r] : done)
    if (r["phase"] == "table") k = std::max(k, r["trial"].get<int>() + 1);
  return k;
}

std::string trajectory_name(int row, const std::string& controller, int trial) {
  return "trajectories/r" + std::to_string(row) + "-" + controller + "-t" + std::to_string(trial) + ".csv";
}

void write_trajectory(const fs::path& p, const System& system, const Matrix& x, double dt, int stride) {
  fs::create_directories(p.parent_path());
  write_file_atomically(p.string(), [&](std::ostream& out) {
    out << "t";
    for (const auto& s : system.state_names()) out << ',' << s;
    out << '\n';
    for (Eigen::Index k = 0; k < x.cols(); k += stride) {
      out << k * dt;
      for (Eigen::Index i = 0; i < x.rows(); ++i) out << ',' << x(i, k);
      out << '\n';
    }
  });
}

Matrix read_trajectory(const fs::path& p, std::vector<std::string>& header) {
  std::ifstream in(p);
  if (!in || in.peek() == std::ifstream::traits_type::eof())
    throw InvalidSetting("results", "the trajectory '" + p.string() + "' is missing");
  try {
    return read_numeric_csv(in, p.string(), &header, "results", /*finite_only=*/false);  // a diverged state is NaN
  } catch (const InvalidSetting&) {
    throw InvalidSetting("results", "the trajectory '" + p.string() + "' is corrupted");
  }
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

}  // namespace mppi_jump::experiment
