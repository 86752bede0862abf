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

Matrix read_numeric_csv(const std::string& path, std::vector<std::string>* header) {
  std::ifstream in(path);
  if (!in) throw InvalidSetting("controls file", "cannot read '" + path + "'");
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
