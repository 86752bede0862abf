// mppi-jump update: one optimisation iteration (Algorithm 1's loop body), with a full trace.
#include <cstdio>
#include <memory>

#include "cli.hpp"
#include "mppi_jump/engine/files.hpp"
#include "mppi_jump/engine/provenance.hpp"
#include "mppi_jump/engine/records.hpp"

namespace mppi_jump::cli {

using namespace mppi_jump::engine;
using nlohmann::json;

namespace {

struct UpdateFlags {
  SettingFlags settings;
  std::string controls, iteration = "0", trace, output;
};

int run(const UpdateFlags& f) {
  const unsigned long long iteration = parse_iteration(f.iteration);
  const Config c = resolve_config(f.settings);
  const auto system = make_system(c);
  const MpcSettings settings = make_mpc_settings(c, *system);
  const std::string& implementation = f.settings.implementation;
  check_memory(*system, c, true, !f.trace.empty(), implementation == "reference");
  require_writable_output("trace", f.trace);
  require_writable_output("output", f.output);
  std::optional<ControlSequence> U;
  if (!f.controls.empty()) {
    const Matrix rows = read_numeric_csv(f.controls);
    if (rows.cols() != system->control_dim() || rows.rows() != c.horizon)
      throw InvalidSetting("controls file", "must have horizon (" + std::to_string(c.horizon) + ") rows and " +
                                                std::to_string(system->control_dim()) + " columns (got " +
                                                std::to_string(rows.rows()) + "x" + std::to_string(rows.cols()) + ")");
    U = rows.transpose();
  }
  const UpdateOutcome u = one_update(c, settings, *system, find_implementation(implementation), U ? &*U : nullptr,
                                     iteration);
  const IterationResult& r = u.result;
  const auto& d = r.weights.diagnostics;
  if (!f.trace.empty())
    write_file_atomically(f.trace, [&](std::ostream& out) {
      json j = update_trace(c, *system, iteration, u);
      j["provenance"] = output_provenance(implementation, c.seed);
      out << j.dump() << '\n';
    });
  if (!f.output.empty())
    write_file_atomically(f.output, [&](std::ostream& out) {
      out << csv_provenance(implementation, c.seed);
      for (Eigen::Index i = 0; i < r.controls.rows(); ++i) out << (i ? "," : "") << "u" << i;
      out << '\n';
      for (Eigen::Index j = 0; j < r.controls.cols(); ++j) {
        for (Eigen::Index i = 0; i < r.controls.rows(); ++i) out << (i ? "," : "") << r.controls(i, j);
        out << '\n';
      }
    });
  std::printf("%s update (%s law), %d samples: min cost %.6g, effective sample size %.1f, "
              "non-finite costs %d; u_0 %s -> %s\n",
              system->name().c_str(), c.law.c_str(), d.samples, d.min_cost, d.effective_sample_size,
              d.nonfinite_costs, vector_text(u.controls_before.col(0)).c_str(), vector_text(r.controls.col(0)).c_str());
  return 0;
}

}  // namespace

Command add_update_command(CLI::App& app) {
  auto f = std::make_shared<UpdateFlags>();
  auto* cmd = app.add_subcommand("update", "one optimisation iteration, with a full trace");
  add_controller_flags(cmd, f->settings);
  cmd->add_option("--controls", f->controls, "nominal controls CSV (horizon rows); default u_init");
  cmd->add_option("--iteration", f->iteration, "the key's iteration field (and k of the step size)");
  cmd->add_option("--trace", f->trace, "JSON with every sample's noise, costs and weight");
  cmd->add_option("--output", f->output, "CSV of the updated controls");
  return {cmd, [f] { return run(*f); }};
}

}  // namespace mppi_jump::cli
