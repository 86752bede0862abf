#include "output.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "config.hpp"
#include "mppi_jump/validation.hpp"

namespace mppi_jump::app {

using json_t = nlohmann::json;

void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp);
    if (!out) throw InvalidSetting("output file", "cannot write '" + path + "'");
    out.precision(17);
    try {
      write(out);
    } catch (...) {
      out.close();
      std::remove(tmp.c_str());
      throw;
    }
    out.flush();
    if (!out) {
      std::remove(tmp.c_str());
      throw InvalidSetting("output file", "writing '" + path + "' failed");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw InvalidSetting("output file", "cannot write '" + path + "': " + ec.message());
  }
}

void require_writable_output(const std::string& field, const std::string& path) {
  if (path.empty()) return;
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw InvalidSetting(field, "'" + path + "' is a directory, not a file");
  const std::filesystem::path target(path);
  const std::filesystem::path folder = target.has_parent_path() ? target.parent_path() : ".";
  if (!std::filesystem::is_directory(folder, ec))
    throw InvalidSetting(field, "cannot write '" + path + "': the folder '" + folder.string() + "' does not exist");
  const std::string probe = path + ".probe." + std::to_string(::getpid());
  {
    std::ofstream out(probe);
    if (!out) throw InvalidSetting(field, "cannot write '" + path + "' (no permission in '" + folder.string() + "'?)");
  }
  std::remove(probe.c_str());
}

void require_readable_file(const std::string& field, const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw InvalidSetting(field, "'" + path + "' is a directory, not a file");
}

Matrix read_numeric_csv(const std::string& path, std::vector<std::string>* header) {
  require_readable_file("controls file", path);
  std::ifstream in(path);
  if (!in) throw InvalidSetting("controls file", "cannot read '" + path + "'");
  return read_numeric_csv(in, path, header);
}

Matrix read_numeric_csv(std::istream& in, const std::string& path, std::vector<std::string>* header) {
  std::string line;
  if (!std::getline(in, line)) throw InvalidSetting("controls file", "'" + path + "' is empty");
  std::vector<std::string> names;
  {
    std::stringstream ss(line);
    std::string item;
    while (std::getline(ss, item, ',')) names.push_back(item);
  }
  std::vector<std::vector<double>> rows;
  int line_number = 1;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.empty()) continue;
    std::vector<double> row;
    std::stringstream ss(line);
    std::string item;
    while (std::getline(ss, item, ',')) {
      const auto v = parse_finite_number(item);
      if (!v)
        throw InvalidSetting("controls file", "'" + path + "' line " + std::to_string(line_number) +
                                                  ": '" + item + "' is not a finite number");
      row.push_back(*v);
    }
    if (row.size() != names.size())
      throw InvalidSetting("controls file", "'" + path + "' line " + std::to_string(line_number) +
                                                ": " + std::to_string(row.size()) + " columns, header has " +
                                                std::to_string(names.size()));
    rows.push_back(std::move(row));
  }
  Matrix m(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(names.size()));
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (std::size_t j = 0; j < names.size(); ++j) m(i, j) = rows[i][j];
  if (header) *header = names;
  return m;
}

json_t read_json_file(const std::string& path, const std::string& field) {
  require_readable_file(field, path);
  std::ifstream in(path);
  if (!in) throw InvalidSetting(field, "cannot read '" + path + "'");
  return parse_json(in, path, field);
}

// libstdc++'s filebuf throws on a read error (e.g. a directory), so that is caught and named too.
json_t parse_json(std::istream& in, const std::string& path, const std::string& field) {
  try {
    return json_t::parse(in);
  } catch (const json_t::exception& e) {
    throw InvalidSetting(field, "'" + path + "' is not valid JSON: " + e.what());
  } catch (const std::ios_base::failure& e) {
    throw InvalidSetting(field, "cannot read '" + path + "': " + e.what());
  }
}

json_t compare_trials_from_json(const json_t& previous, const json_t& settings, const std::string& path) {
  if (!previous.is_object() || !previous.contains("settings") || previous["settings"] != settings)
    throw InvalidSetting("results", "'" + path + "' was made with other settings; "
                                    "use another file or the same settings to resume");
  json_t trials = previous.value("trials", json_t::array());
  if (!trials.is_array()) throw InvalidSetting("results", "'" + path + "': 'trials' must be a list");
  for (std::size_t i = 0; i < trials.size(); ++i) {
    const json_t& t = trials[i];
    const std::string where = "'" + path + "' trial record " + std::to_string(i);
    if (!t.is_object()) throw InvalidSetting("results", where + " is not an object");
    if (!t.contains("trial")) throw InvalidSetting("results", where + " has no 'trial'");
    json_integer(t["trial"], "results trial", 0, 2147483647);
    if (!t.contains("controller") || !t["controller"].is_string() ||
        (t["controller"] != "new" && t["controller"] != "old"))
      throw InvalidSetting("results", where + ": 'controller' must be \"new\" or \"old\"");
    if (!t.contains("success") || !t["success"].is_boolean())
      throw InvalidSetting("results", where + ": 'success' must be true or false");
    if (!t.contains("running_cost") || !t["running_cost"].is_number())
      throw InvalidSetting("results", where + ": 'running_cost' must be a number");
    if (!t.contains("outcome") || !t["outcome"].is_string())
      throw InvalidSetting("results", where + ": 'outcome' must be a string");
  }
  return trials;
}

const json_t* find_compare_trial(const json_t& trials, int trial, const std::string& controller) {
  for (const auto& t : trials)
    if (t["trial"] == trial && t["controller"] == controller) return &t;
  return nullptr;
}

PairedSummary paired_summary(const json_t& trials, int count) {
  PairedSummary s;
  for (int trial = 0; trial < count; ++trial) {
    const json_t* n = find_compare_trial(trials, trial, "new");
    const json_t* o = find_compare_trial(trials, trial, "old");
    if (!n || !o) throw std::logic_error("paired_summary: trial " + std::to_string(trial) + " is missing");
    const bool sn = (*n)["success"].get<bool>(), so = (*o)["success"].get<bool>();
    s.success_new += sn;
    s.success_old += so;
    s.only_new += sn && !so;
    s.only_old += so && !sn;
    s.mean_cost_new += (*n)["running_cost"].get<double>() / count;
    s.mean_cost_old += (*o)["running_cost"].get<double>() / count;
  }
  return s;
}

namespace {

nlohmann::json columns_json(const Matrix& m, Eigen::Index count) {
  nlohmann::json out = nlohmann::json::array();
  for (Eigen::Index j = 0; j < count; ++j)
    out.push_back(std::vector<double>(m.col(j).data(), m.col(j).data() + m.rows()));
  return out;
}

void columns_from_json(const nlohmann::json& j, Matrix& m, Eigen::Index count, const char* what) {
  if (!j.is_array() || static_cast<Eigen::Index>(j.size()) != count)
    throw InvalidSetting("checkpoint", std::string("'") + what + "' has the wrong number of columns");
  for (Eigen::Index c = 0; c < count; ++c) {
    const auto v = j[static_cast<std::size_t>(c)].get<std::vector<double>>();
    if (static_cast<Eigen::Index>(v.size()) != m.rows())
      throw InvalidSetting("checkpoint", std::string("'") + what + "' has the wrong number of rows");
    m.col(c) = Eigen::Map<const Vector>(v.data(), m.rows());
  }
}

}  // namespace

nlohmann::json checkpoint_to_json(const EpisodeCheckpoint& c, const nlohmann::json& settings) {
  const EpisodeResult& e = c.so_far;
  const Eigen::Index t = c.next_step;
  return {{"settings", settings},
          {"next_step", c.next_step},
          {"controls", columns_json(c.controls, c.controls.cols())},
          {"states", columns_json(e.states, t + 1)},
          {"executed_controls", columns_json(e.controls, t)},
          {"true_diffusion", columns_json(e.true_diffusion, t)},
          {"true_marks", columns_json(e.true_marks, t)},
          {"true_jumps", std::vector<int>(e.true_jumps.begin(), e.true_jumps.begin() + t)},
          {"running_cost", e.running_cost},
          {"nonfinite_samples", e.nonfinite_samples},
          {"min_effective_sample_size", e.min_effective_sample_size},
          {"effective_sample_sizes", e.effective_sample_sizes}};
}

EpisodeCheckpoint checkpoint_from_json(const nlohmann::json& j, const nlohmann::json& settings,
                                       const System& system, int steps, int horizon) {
  if (!j.is_object() || !j.contains("settings") || j["settings"] != settings)
    throw InvalidSetting("checkpoint", "was written with other settings; use another file or the same settings");
  try {
    EpisodeCheckpoint c;
    c.next_step = static_cast<int>(json_integer(j.at("next_step"), "checkpoint next_step", 0, steps));
    if (c.next_step < 0 || c.next_step > steps)
      throw InvalidSetting("checkpoint", "next_step is outside 0.." + std::to_string(steps));
    const Eigen::Index t = c.next_step;
    c.controls.resize(system.control_dim(), horizon);
    columns_from_json(j.at("controls"), c.controls, horizon, "controls");
    EpisodeResult& e = c.so_far;
    e.states = Matrix::Zero(system.state_dim(), steps + 1);
    e.controls = Matrix::Zero(system.control_dim(), steps);
    e.true_diffusion = Matrix::Zero(system.diffusion_dim(), steps);
    e.true_marks = Matrix::Zero(system.jump_dim(), steps);
    e.true_jumps.assign(steps, 0);
    columns_from_json(j.at("states"), e.states, t + 1, "states");
    columns_from_json(j.at("executed_controls"), e.controls, t, "executed_controls");
    columns_from_json(j.at("true_diffusion"), e.true_diffusion, t, "true_diffusion");
    columns_from_json(j.at("true_marks"), e.true_marks, t, "true_marks");
    const json_t& jumps = j.at("true_jumps");
    if (!jumps.is_array() || static_cast<Eigen::Index>(jumps.size()) != t)
      throw InvalidSetting("checkpoint", "'true_jumps' has the wrong length");
    for (Eigen::Index i = 0; i < t; ++i)
      e.true_jumps[i] = static_cast<char>(json_integer(jumps[static_cast<std::size_t>(i)], "checkpoint true_jumps", 0, 1));
    e.running_cost = j.at("running_cost").get<double>();
    e.nonfinite_samples = json_integer(j.at("nonfinite_samples"), "checkpoint nonfinite_samples", 0, 9223372036854775807LL);
    e.min_effective_sample_size = j.at("min_effective_sample_size").get<double>();
    e.effective_sample_sizes = j.at("effective_sample_sizes").get<std::vector<double>>();
    return c;
  } catch (const nlohmann::json::exception& error) {
    throw InvalidSetting("checkpoint", std::string("is malformed: ") + error.what());
  }
}

namespace {
std::string number(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  return buffer;
}
}  // namespace

void write_episode_csv(std::ostream& out, const System& system, const EpisodeResult& e, double dt) {
  out << "t";
  for (const auto& name : system.state_names()) out << ',' << name;
  for (Eigen::Index i = 0; i < system.control_dim(); ++i) out << ",u" << i;
  for (Eigen::Index i = 0; i < system.diffusion_dim(); ++i) out << ",eps" << i;
  out << ",jump";
  for (Eigen::Index i = 0; i < system.jump_dim(); ++i) out << ",mark" << i;
  out << '\n';
  const Eigen::Index T = e.controls.cols();
  for (Eigen::Index t = 0; t <= T; ++t) {
    out << t * dt;
    for (Eigen::Index i = 0; i < e.states.rows(); ++i) out << ',' << e.states(i, t);
    // The last row has the final state only: no control or noise is applied from it.
    for (Eigen::Index i = 0; i < e.controls.rows(); ++i) out << ',' << (t < T ? number(e.controls(i, t)) : "");
    for (Eigen::Index i = 0; i < e.true_diffusion.rows(); ++i) out << ',' << (t < T ? number(e.true_diffusion(i, t)) : "");
    out << ',' << (t < T ? std::to_string(int(e.true_jumps[t])) : "");
    for (Eigen::Index i = 0; i < e.true_marks.rows(); ++i) out << ',' << (t < T ? number(e.true_marks(i, t)) : "");
    out << '\n';
  }
}

}  // namespace mppi_jump::app
