// mppi-jump sample: the raw noise streams (ε, jump flag, mark) to CSV, for testing them in another tool.
#include <cstdio>
#include <memory>

#include "cli.hpp"
#include "mppi_jump/engine/files.hpp"
#include "mppi_jump/engine/provenance.hpp"
#include "mppi_jump/noise.hpp"

namespace mppi_jump::cli {

using namespace mppi_jump::engine;

namespace {

struct SampleFlags {
  SettingFlags settings;
  std::string iteration = "0", stream = "sampling", output;
};

int run(const SampleFlags& flags) {
  const SettingFlags& f = flags.settings;
  const std::string &stream = flags.stream, &output = flags.output;
  if (stream != "sampling" && stream != "true")  // before the settings: the battery's order
    throw InvalidSetting("stream", "must be sampling or true (got " + quote_input(stream) + ")");
  const unsigned long long iteration = parse_iteration(flags.iteration);
  require_output_named("output", output);
  const Config c = resolve_config(f);
  const auto system = make_system(c);
  const MpcSettings settings = make_mpc_settings(c, *system);
  const NoiseStream s = noise_stream(c, settings, *system, stream);
  // The CSV (about 25 bytes a number) is bounded like memory: refused before it fills a disk.
  const double rows = static_cast<double>(s.samples) * s.steps;
  const double gib = rows * 25.0 * static_cast<double>(3 + system->diffusion_dim() + system->jump_dim()) /
                     (1024.0 * 1024.0 * 1024.0);
  const double limit_gib = memory_limit_gib();
  if (gib > limit_gib) {
    char text[240];
    std::snprintf(text, sizeof text,
                  "%s (%d x %d rows) would write %.1f GiB of CSV, above the limit of %.1f GiB "
                  "(MPPI_JUMP_MEMORY_LIMIT_GIB raises it)",
                  stream == "true" ? "steps" : "samples x horizon", s.samples, s.steps, gib, limit_gib);
    throw InvalidSetting(stream == "true" ? "steps" : "samples", text);
  }
  write_file_atomically(output, [&](std::ostream& out) {
    out << csv_provenance("reference", c.seed);  // the streams are the reference's
    out << "sample,step";
    for (Eigen::Index i = 0; i < system->diffusion_dim(); ++i) out << ",eps" << i;
    out << ",jump";
    for (Eigen::Index i = 0; i < system->jump_dim(); ++i) out << ",mark" << i;
    out << '\n';
    for_each_draw(s, iteration, [&](int m, int i, const StepNoise& n) {
      out << m << ',' << i;
      for (Eigen::Index k = 0; k < n.diffusion.size(); ++k) out << ',' << n.diffusion[k];
      out << ',' << int(n.jump);
      for (Eigen::Index k = 0; k < n.mark.size(); ++k) out << ',' << n.mark[k];
      out << '\n';
    });
  });
  std::printf("wrote %d sample(s) x %d steps of the %s noise (seed %llu, iteration %llu, %s, jumps %s) to %s\n",
              s.samples, s.steps, stream.c_str(), c.seed, iteration,
              stream == "true" ? "Sigma_D" : "c*Sigma_D", s.jumps ? "on" : "off", output.c_str());
  return 0;
}

}  // namespace

Command add_sample_command(CLI::App& app) {
  auto f = std::make_shared<SampleFlags>();
  auto* cmd = app.add_subcommand("sample", "write the raw noise streams (ε, jump flag, mark) to CSV");
  add_controller_flags(cmd, f->settings);
  cmd->add_option("--iteration", f->iteration, "the key's iteration field (the trial, for --stream true)");
  cmd->add_option("--stream", f->stream, "sampling (the rollouts' streams, default) | true (the true system's, --steps rows)");
  cmd->add_option("--output", f->output, "CSV to write")->required();
  return {cmd, [f] { return run(*f); }};
}

}  // namespace mppi_jump::cli
