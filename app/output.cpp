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
  std::string line;
  int line_number = 0;
  // Leading '#' lines are comments: the provenance line the program writes (csv_provenance).
  do {
    if (!std::getline(in, line)) throw InvalidSetting("controls file", "'" + path + "' is empty");
    ++line_number;
  } while (!line.empty() && line[0] == '#');
  std::vector<std::string> names;
  {
    std::stringstream ss(line);
    std::string item;
    while (std::getline(ss, item, ',')) names.push_back(item);
  }
  std::vector<std::vector<double>> rows;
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
    c.next_step = j.at("next_step").get<int>();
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
    const auto jumps = j.at("true_jumps").get<std::vector<int>>();
    if (static_cast<Eigen::Index>(jumps.size()) != t)
      throw InvalidSetting("checkpoint", "'true_jumps' has the wrong length");
    for (Eigen::Index i = 0; i < t; ++i) e.true_jumps[i] = static_cast<char>(jumps[i] != 0);
    e.running_cost = j.at("running_cost").get<double>();
    e.nonfinite_samples = j.at("nonfinite_samples").get<long long>();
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
