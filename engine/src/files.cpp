#include "mppi_jump/engine/files.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "mppi_jump/engine/settings.hpp"
#include "mppi_jump/validation.hpp"

namespace mppi_jump::engine {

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
    throw InvalidSetting(field, "cannot write '" + path + "': '" + folder.string() +
                                    (std::filesystem::exists(folder, ec) ? "' is not a folder" : "' does not exist"));
  const std::string probe = path + ".probe." + std::to_string(::getpid());
  errno = 0;
  {
    std::ofstream out(probe);
    if (!out)
      throw InvalidSetting(field, "cannot write '" + path + "' in the folder '" + folder.string() +
                                      "': " + (errno ? std::strerror(errno) : "no permission?"));
  }
  std::remove(probe.c_str());
}

void require_writable_folder(const std::string& field, const std::string& folder) {
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec || !std::filesystem::is_directory(folder))
    throw InvalidSetting(field, "cannot create the folder '" + folder + "'" + (ec ? ": " + ec.message() : ""));
  const std::filesystem::path probe = std::filesystem::path(folder) / (".write-test." + std::to_string(::getpid()));
  {
    std::ofstream out(probe);
    if (!(out << "x")) throw InvalidSetting(field, "cannot write in '" + folder + "'");
  }
  std::filesystem::remove(probe, ec);
}

void require_output_named(const std::string& field, const std::string& path) {
  if (path.empty()) throw InvalidSetting(field, "must name a file to write (got an empty path)");
  require_writable_output(field, path);
}

void require_readable_file(const std::string& field, const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw InvalidSetting(field, "'" + path + "' is a directory, not a file");
}

void require_size_at_most(const std::string& field, const std::string& path, std::uintmax_t bytes, const char* what) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return;  // a pipe, or missing: reported when read
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec || size <= bytes) return;
  char text[200];
  std::snprintf(text, sizeof text, "is %.1f MiB; %s is at most %.0f MiB", size / 1048576.0, what, bytes / 1048576.0);
  throw InvalidSetting(field, "'" + path + "' " + text);
}

Matrix read_numeric_csv(const std::string& path, std::vector<std::string>* header) {
  require_readable_file("controls file", path);
  std::ifstream in(path);
  if (!in) throw InvalidSetting("controls file", "cannot read '" + path + "'");
  return read_numeric_csv(in, path, header);
}

Matrix read_numeric_csv(std::istream& in, const std::string& path, std::vector<std::string>* header) {
  return read_numeric_csv(in, path, header, "controls file", true);
}

namespace {
// A whole cell as a number: finite (parse_finite_number), or also "nan"/"inf" as strtod reads them.
std::optional<double> csv_number(const std::string& item, bool finite_only) {
  if (finite_only) return parse_finite_number(item);
  if (item.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(item.c_str(), &end);
  if (*end != '\0') return std::nullopt;
  return v;
}
}  // namespace

Matrix read_numeric_csv(std::istream& in, const std::string& path, std::vector<std::string>* header,
                        const std::string& field, bool finite_only) {
  std::string line;
  int line_number = 0;
  // Leading '#' lines are comments: the provenance line the program writes (csv_provenance).
  do {
    if (!std::getline(in, line))
      throw InvalidSetting(field, "'" + path + "' is empty (expected a header line such as u0)");
    ++line_number;
  } while (!line.empty() && line[0] == '#');
  std::vector<std::string> names;
  {
    std::stringstream ss(line);
    std::string item;
    bool numeric = true;
    while (std::getline(ss, item, ',')) {
      names.push_back(item);
      numeric = numeric && csv_number(item, finite_only).has_value();
    }
    // A file without its header would silently lose its first row.
    if (names.empty() || numeric)
      throw InvalidSetting(field, "'" + path + "' line " + std::to_string(line_number) +
                                                " must be a header of column names such as u0 (got " +
                                                quote_input(line) + ")");
  }
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.empty()) continue;
    std::vector<double> row;
    std::stringstream ss(line);
    std::string item;
    while (std::getline(ss, item, ',')) {
      const auto v = csv_number(item, finite_only);
      if (!v)
        throw InvalidSetting(field, "'" + path + "' line " + std::to_string(line_number) +
                                                  ": " + quote_input(item) + (finite_only ? " is not a finite number" : " is not a number"));
      row.push_back(*v);
    }
    if (row.size() != names.size())
      throw InvalidSetting(field, "'" + path + "' line " + std::to_string(line_number) +
                                                ": " + std::to_string(row.size()) + " columns, header has " +
                                                std::to_string(names.size()));
    rows.push_back(std::move(row));
  }
  if (in.bad()) throw InvalidSetting(field, "cannot read '" + path + "'");
  Matrix m(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(names.size()));
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (std::size_t j = 0; j < names.size(); ++j) m(i, j) = rows[i][j];
  if (header) *header = names;
  return m;
}

namespace {

nlohmann::json columns_json(const Matrix& m, Eigen::Index count) {
  nlohmann::json out = nlohmann::json::array();
  for (Eigen::Index j = 0; j < count; ++j)
    out.push_back(std::vector<double>(m.col(j).data(), m.col(j).data() + m.rows()));
  return out;
}

std::string in_file(const std::string& path) { return path.empty() ? std::string() : "'" + path + "' "; }

void columns_from_json(const nlohmann::json& j, Matrix& m, Eigen::Index count, const char* what,
                       const std::string& path) {
  if (!j.is_array() || static_cast<Eigen::Index>(j.size()) != count)
    throw InvalidSetting("checkpoint", in_file(path) + "is corrupted: '" + what + "' must have " +
                                           std::to_string(count) + " columns");
  for (Eigen::Index c = 0; c < count; ++c) {
    const auto& column = j[static_cast<std::size_t>(c)];
    std::vector<double> v;
    if (column.is_array())
      for (const auto& x : column)
        if (x.is_number()) v.push_back(x.get<double>());
    if (!column.is_array() || v.size() != column.size())
      throw InvalidSetting("checkpoint", in_file(path) + "is corrupted: '" + what + "' must hold lists of numbers");
    if (static_cast<Eigen::Index>(v.size()) != m.rows())
      throw InvalidSetting("checkpoint", in_file(path) + "is corrupted: '" + what + "' must have " +
                                             std::to_string(m.rows()) + " rows");
    m.col(c) = Eigen::Map<const Vector>(v.data(), m.rows());
  }
}

}  // namespace

nlohmann::json finite_or_text(double v) {
  if (std::isfinite(v)) return v;
  return std::isnan(v) ? "nan" : v > 0 ? "inf" : "-inf";
}

std::optional<double> number_or_text(const nlohmann::json& v) {
  if (v.is_number()) return v.get<double>();
  if (v == "nan") return std::nan("");
  if (v == "inf") return HUGE_VAL;
  if (v == "-inf") return -HUGE_VAL;
  return std::nullopt;
}

std::string settings_difference(const nlohmann::json& stored, const nlohmann::json& now) {
  if (!stored.is_object()) return "the file holds no settings object";
  std::string out;
  int shown = 0;
  auto add = [&](const std::string& key, const std::string& text) {
    if (shown++ < 3) out += (out.empty() ? "" : "; ") + key + " " + text;
  };
  for (const auto& [key, v] : now.items()) {
    if (!stored.contains(key)) add(key, "is missing in the file, " + now[key].dump() + " now");
    else if (stored[key] != v) add(key, "is " + stored[key].dump() + " in the file, " + v.dump() + " now");
  }
  for (const auto& [key, v] : stored.items())
    if (!now.contains(key)) add(key, "is " + v.dump() + " in the file, not set now");
  if (shown > 3) out += "; and " + std::to_string(shown - 3) + " more";
  return shorten_echoes(out);
}

void require_format(const std::string& field, const std::string& path, const nlohmann::json& j,
                    const char* expected) {
  const std::string want = std::string("\"") + expected + "\"";
  if (!j.is_object() || !j.contains("format"))
    throw InvalidSetting(field, "'" + path + "' has no \"format\" field (expected " + want +
                                    "): not a file of this version of mppi-jump; delete it or use another file");
  if (j["format"] != expected)
    throw InvalidSetting(field, "'" + path + "' has format " + shorten_echoes(j["format"].dump()) + ", expected " +
                                    want + " (another version of mppi-jump?); delete it or use another file");
}

namespace {
// A checkpoint's per-iteration list (the ESS, R8's temperatures) as JSON, non-finite values as text.
nlohmann::json per_iteration_json(const std::vector<double>& values) {
  nlohmann::json out = nlohmann::json::array();
  for (double v : values) out.push_back(finite_or_text(v));
  return out;
}
}  // namespace

nlohmann::json checkpoint_to_json(const EpisodeCheckpoint& c, const nlohmann::json& settings) {
  const EpisodeResult& e = c.so_far;
  const Eigen::Index t = c.next_step;
  nlohmann::json out = {{"format", kCheckpointFormat},
          {"settings", settings},
          {"next_step", c.next_step},
          {"controls", columns_json(c.controls, c.controls.cols())},
          {"states", columns_json(e.states, t + 1)},
          {"executed_controls", columns_json(e.controls, t)},
          {"true_diffusion", columns_json(e.true_diffusion, t)},
          {"true_marks", columns_json(e.true_marks, t)},
          {"true_jumps", std::vector<int>(e.true_jumps.begin(), e.true_jumps.begin() + t)},
          {"running_cost", finite_or_text(e.running_cost)},
          {"nonfinite_samples", e.nonfinite_samples},
          {"min_effective_sample_size", finite_or_text(e.min_effective_sample_size)},
          {"effective_sample_sizes", per_iteration_json(e.effective_sample_sizes)}};
  // R8's adapted temperatures, only where an ESS band made them (other checkpoints keep their bytes).
  if (!e.temperatures.empty()) out["temperatures"] = per_iteration_json(e.temperatures);
  return out;
}

// A file to resume from (checkpoint, results): this version's format and the same settings, or
// InvalidSetting naming `field` with the settings that differ.
void require_resumable(const std::string& field, const std::string& path, const nlohmann::json& j,
                       const char* format, const nlohmann::json& settings) {
  require_format(field, path, j, format);
  if (!j.contains("settings") || j["settings"] != settings)
    throw InvalidSetting(field, "'" + path + "' was made with other settings (" +
                                    settings_difference(j.value("settings", nlohmann::json()), settings) +
                                    "); use another file or the same settings to resume");
}

EpisodeCheckpoint checkpoint_from_json(const nlohmann::json& j, const nlohmann::json& settings,
                                       const System& system, int steps, int horizon, int iterations,
                                       const std::string& path) {
  require_resumable("checkpoint", path, j, kCheckpointFormat, settings);
  auto corrupted = [&](const std::string& what) {
    return InvalidSetting("checkpoint", "'" + path + "' is corrupted: " + what + "; delete it to start over");
  };
  auto number = [&](const char* key) {
    const auto v = j.contains(key) ? number_or_text(j[key]) : std::nullopt;
    if (!v) throw corrupted(std::string("'") + key + "' must be a number");
    return *v;
  };
  auto integer = [&](const char* key) -> long long {
    if (!j.contains(key) || !j[key].is_number_integer()) throw corrupted(std::string("'") + key + "' must be an integer");
    return j[key].get<long long>();
  };
  EpisodeCheckpoint c;
  const long long next = integer("next_step");
  if (next < 0 || next > steps) throw corrupted("'next_step' must be in 0.." + std::to_string(steps));
  c.next_step = static_cast<int>(next);
  const Eigen::Index t = c.next_step;
  for (const char* key : {"controls", "states", "executed_controls", "true_diffusion", "true_marks", "true_jumps",
                          "effective_sample_sizes"})
    if (!j.contains(key)) throw corrupted(std::string("'") + key + "' is missing");
  c.controls.resize(system.control_dim(), horizon);
  columns_from_json(j["controls"], c.controls, horizon, "controls", path);
  EpisodeResult& e = c.so_far;
  e.states = Matrix::Zero(system.state_dim(), steps + 1);
  e.controls = Matrix::Zero(system.control_dim(), steps);
  e.true_diffusion = Matrix::Zero(system.diffusion_dim(), steps);
  e.true_marks = Matrix::Zero(system.jump_dim(), steps);
  e.true_jumps.assign(steps, 0);
  columns_from_json(j["states"], e.states, t + 1, "states", path);
  columns_from_json(j["executed_controls"], e.controls, t, "executed_controls", path);
  columns_from_json(j["true_diffusion"], e.true_diffusion, t, "true_diffusion", path);
  columns_from_json(j["true_marks"], e.true_marks, t, "true_marks", path);
  const auto& jumps = j["true_jumps"];
  if (!jumps.is_array() || static_cast<Eigen::Index>(jumps.size()) != t)
    throw corrupted("'true_jumps' must have " + std::to_string(t) + " entries");
  for (Eigen::Index i = 0; i < t; ++i) {
    const auto& v = jumps[static_cast<std::size_t>(i)];
    if (v != 0 && v != 1) throw corrupted("'true_jumps' must hold 0 or 1");
    e.true_jumps[i] = static_cast<char>(v == 1);
  }
  e.running_cost = number("running_cost");
  e.nonfinite_samples = integer("nonfinite_samples");
  e.min_effective_sample_size = number("min_effective_sample_size");
  // One value per iteration of the steps done: the ESS (numbers) and R8's temperatures (positive).
  const std::size_t expected = static_cast<std::size_t>(t) * static_cast<std::size_t>(std::max(iterations, 0));
  auto per_iteration = [&](const char* key, bool positive, std::vector<double>& into) {
    const auto& list = j[key];
    if (!list.is_array() || list.size() != expected)
      throw corrupted(std::string("'") + key + "' must have next_step x iterations = " + std::to_string(expected) +
                      " entries");
    for (const auto& v : list) {
      const auto x = number_or_text(v);
      if (!x || (positive && !(*x > 0)))
        throw corrupted(std::string("'") + key + "' must hold " + (positive ? "positive numbers" : "numbers"));
      into.push_back(*x);
    }
  };
  per_iteration("effective_sample_sizes", false, e.effective_sample_sizes);
  if (j.contains("temperatures")) per_iteration("temperatures", true, e.temperatures);  // R8 (an ESS band)
  return c;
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

// A JSON file given for `field` (config, checkpoint, results). libstdc++'s filebuf throws on a
// read error (e.g. a directory), so that is caught and named too.
nlohmann::json read_json_file(const std::string& path, const std::string& field) {
  require_readable_file(field, path);
  std::ifstream in(path);
  if (!in) throw InvalidSetting(field, "cannot read '" + path + "'");
  return parse_json(in, path, field);
}

nlohmann::json parse_json(std::istream& in, const std::string& path, const std::string& field) {
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InvalidSetting(field, "'" + path + "' is not valid JSON: " + shorten_echoes(e.what()));
  } catch (const std::ios_base::failure& e) {
    throw InvalidSetting(field, "cannot read '" + path + "': " + e.what());
  }
}

// The doubles of an episode summary that may be non-finite (an aborted episode), written to the
// results file as "inf", "-inf" or "nan" so that a resumed comparison reads them back.
constexpr const char* kSummaryNumbers[] = {"running_cost", "min_effective_sample_size", "median_effective_sample_size"};

nlohmann::json results_to_json(nlohmann::json record) {
  for (auto& t : record["trials"])
    for (const char* key : kSummaryNumbers)
      if (t.contains(key) && t[key].is_number_float()) t[key] = finite_or_text(t[key].get<double>());
  return record;
}

namespace {
// The finished trials of a results file, each checked for what compare reads from it.
nlohmann::json results_trials_from_json(const nlohmann::json& file, const std::string& path) {
  if (!file.contains("trials") || !file["trials"].is_array())
    throw InvalidSetting("results", "'" + path + "' is corrupted: 'trials' must be a list; delete it to start over");
  nlohmann::json trials = file["trials"];
  for (std::size_t i = 0; i < trials.size(); ++i) {
    nlohmann::json& t = trials[i];
    auto bad = [&](const std::string& what) {
      return InvalidSetting("results", "'" + path + "' is corrupted: trials[" + std::to_string(i) + "] " + what +
                                           "; delete it to start over");
    };
    if (!t.is_object()) throw bad("must be an object");
    if (!t.contains("trial") || !t["trial"].is_number_integer()) throw bad("needs 'trial', an integer");
    if (!t.contains("controller") || (t["controller"] != "new" && t["controller"] != "old"))
      throw bad("needs 'controller', new or old");
    if (!t.contains("success") || !t["success"].is_boolean()) throw bad("needs 'success', true or false");
    if (!t.contains("outcome") || !t["outcome"].is_string()) throw bad("needs 'outcome', a string");
    for (const char* key : kSummaryNumbers) {
      if (!t.contains(key)) throw bad(std::string("needs '") + key + "', a number");
      const auto v = number_or_text(t[key]);
      if (!v) throw bad(std::string("needs '") + key + "', a number");
      if (t[key].is_string()) t[key] = *v;  // "inf", "-inf", "nan"
    }
  }
  return trials;
}
}  // namespace

nlohmann::json compare_trials_from_json(const nlohmann::json& previous, const nlohmann::json& settings,
                                        const std::string& path) {
  require_resumable("results", path, previous, kCompareResultsFormat, settings);
  return results_trials_from_json(previous, path);
}

const nlohmann::json* find_compare_trial(const nlohmann::json& trials, int trial, const std::string& controller) {
  for (const auto& t : trials)
    if (t["trial"] == trial && t["controller"] == controller) return &t;
  return nullptr;
}

PairedSummary paired_summary(const nlohmann::json& trials, int count) {
  PairedSummary s;
  for (int trial = 0; trial < count; ++trial) {
    const nlohmann::json* n = find_compare_trial(trials, trial, "new");
    const nlohmann::json* o = find_compare_trial(trials, trial, "old");
    if (!n || !o) throw InvalidSetting("results", "trial " + std::to_string(trial) + " is not finished for both controllers");
    const bool sn = (*n)["success"].get<bool>(), so = (*o)["success"].get<bool>();
    s.success_new += sn;
    s.success_old += so;
    s.only_new += sn && !so;
    s.only_old += so && !sn;
    s.mean_cost_new += (*n)["running_cost"].get<double>() / count;  // this order of summation
    s.mean_cost_old += (*o)["running_cost"].get<double>() / count;
  }
  return s;
}

}  // namespace mppi_jump::engine
