// mppi-jump simulate: the true system driven open loop by a control sequence read from CSV.
#include <cstdio>
#include <memory>

#include "cli.hpp"
#include "mppi_jump/engine/files.hpp"
#include "mppi_jump/engine/provenance.hpp"

namespace mppi_jump::cli {

using namespace mppi_jump::engine;

namespace {

struct SimulateFlags {
  SettingFlags settings;
  std::string controls, noise = "on", output;
};

int run(const SimulateFlags& f) {
  if (f.noise != "on" && f.noise != "off")
    throw InvalidSetting("noise", "must be on or off (got " + quote_input(f.noise) + ")");
  require_output_named("output", f.output);
  const Config c = resolve_config(f.settings);
  const auto system = make_system(c);
  std::vector<std::string> header;
  const Matrix rows = read_numeric_csv(f.controls, &header);
  if (rows.cols() != system->control_dim())
    throw InvalidSetting("controls file", "must have " + std::to_string(system->control_dim()) + " columns for " +
                                              system->name() + " (got " + std::to_string(rows.cols()) + ")");
  if (rows.rows() == 0)
    throw InvalidSetting("controls file",
                         "'" + f.controls + "' has a header but no rows (one row per step, at least one)");
  const EpisodeResult e = simulate_open_loop(c, *system, rows.transpose(), f.noise == "on");
  write_file_atomically(f.output, [&](std::ostream& out) {
    out << csv_provenance("reference", c.seed);  // simulate always steps with the reference
    write_episode_csv(out, *system, e, c.dt);
  });
  const Vector x = e.states.col(e.states.cols() - 1);
  std::printf("simulated %lld steps of %s, noise %s; final state %s; wrote %s\n",
              static_cast<long long>(rows.rows()), system->name().c_str(), f.noise.c_str(), vector_text(x).c_str(),
              f.output.c_str());
  return x.allFinite() ? 0 : 1;
}

}  // namespace

Command add_simulate_command(CLI::App& app) {
  auto f = std::make_shared<SimulateFlags>();
  auto* cmd = app.add_subcommand("simulate", "open-loop rollout of a control sequence read from CSV");
  add_model_flags(cmd, f->settings);
  cmd->add_option("--controls", f->controls, "CSV with a header and one column per control, one row per step")->required();
  cmd->add_option("--noise", f->noise, "on (Gaussian and jumps, true-system streams) | off");
  cmd->add_option("--output", f->output, "trajectory CSV to write")->required();
  return {cmd, [f] { return run(*f); }};
}

}  // namespace mppi_jump::cli
