#include "mppi_jump/experiment/figures.hpp"

#include <cstdlib>

#include "mppi_jump/engine/files.hpp"
#include "mppi_jump/engine/provenance.hpp"
#include "mppi_jump/experiment/records.hpp"
#include "mppi_jump/experiment/trial.hpp"
#include "mppi_jump/validation.hpp"

namespace mppi_jump::experiment {

using namespace mppi_jump::engine;

namespace fs = std::filesystem;
using nlohmann::json;

void write_figure1_data(const Experiment& e, const fs::path& dir, const Analysis& a,
                        const std::map<std::string, json>& done) {
  const int r = a.figure1.row, pick = a.figure1.trial;
  const auto system = make_system(e.system);
  for (const std::string name : {"new", "old"}) {
    const Trial t = run_trial(e, a.chosen, e.rows[r], controller_named(e, name), pick, e.seed);
    if (t.record["success"] != done.at(job_key(false, r, name, pick))["success"] ||
        t.record["running_cost"] != done.at(job_key(false, r, name, pick))["running_cost"])
      throw NumericalError("figure 1: rerunning trial " + std::to_string(pick) + " did not give its recorded result");
    const Config c = trial_config(e, e.candidates[a.chosen], e.rows[r], controller_named(e, name), e.seed);
    write_file_atomically((dir / ("figure1_" + name + ".csv")).string(),
                          [&](std::ostream& out) { write_episode_csv(out, *system, t.episode, c.dt); });
  }
}

namespace {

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

}  // namespace

void draw_figures(const fs::path& out) {
  const std::string script = figure_script();
  if (!fs::exists(script)) throw InvalidSetting("figures", "the figure script '" + script + "' is missing");
  const std::string cmd = "/usr/bin/python3 '" + script + "' '" + out.string() + "'";
  const int status = std::system(cmd.c_str());
  if (status != 0)
    throw InvalidSetting("figures", "drawing failed (" + cmd + "); the data are saved, rerun `mppi-jump reproduce "
                                    "figures --out " + out.string() + "` once python3-matplotlib is installed");
}

}  // namespace mppi_jump::experiment
