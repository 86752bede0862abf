// mppi-jump run: one closed-loop episode of Algorithm 1, resumable from a checkpoint.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "cli.hpp"
#include "mppi_jump/engine/files.hpp"
#include "mppi_jump/engine/provenance.hpp"
#include "mppi_jump/engine/records.hpp"

namespace mppi_jump::cli {

using namespace mppi_jump::engine;
using nlohmann::json;

namespace {

struct RunFlags {
  SettingFlags settings;
  std::string trajectory, checkpoint;
  int checkpoint_every = 25;
  bool as_json = false, progress = false;
};

void print_episode(const System& system, const Config& c, const EpisodeResult& e) {
  const EpisodeSummary s = summarize_episode(e);
  std::printf("%s, controller %s, law %s: %s (%s)\n", system.name().c_str(), c.controller.c_str(),
              c.law.c_str(), e.outcome.success ? "success" : "failure", e.outcome.reason.c_str());
  std::printf("  final state      %s\n", vector_text(e.states.col(e.states.cols() - 1)).c_str());
  std::printf("  running cost     %.6g over %lld steps\n", e.running_cost, s.steps_executed);
  std::printf("  true-system jumps %d, non-finite samples %lld, effective sample size min %.1f, median %.1f\n",
              s.true_jumps, e.nonfinite_samples, e.min_effective_sample_size, s.median_effective_sample_size);
}

int run(const RunFlags& f) {
  if (f.checkpoint_every < 1)
    throw InvalidSetting("checkpoint_every", "must be >= 1 (got " + std::to_string(f.checkpoint_every) + ")");
  const Config c = resolve_config(f.settings);
  const auto system = make_system(c);
  const MpcSettings settings = make_mpc_settings(c, *system);
  const std::string& implementation = f.settings.implementation;
  check_memory(*system, c, false, false, implementation == "reference");
  require_writable_output("trajectory", f.trajectory);
  require_writable_output("checkpoint", f.checkpoint);
  // Resume: the checkpoint holds the settings and the episode up to its next step.
  std::optional<EpisodeCheckpoint> resume;
  CheckpointCallback save;
  if (!f.checkpoint.empty()) {
    const json settings_json = to_json(c);
    // Present (even if unreadable: it is refused, not overwritten) or absent (a fresh start).
    std::error_code ec;
    if (std::filesystem::exists(f.checkpoint, ec)) {
      resume = checkpoint_from_json(read_json_file(f.checkpoint, "checkpoint"), settings_json, *system, c.steps,
                                    c.horizon, c.iterations, f.checkpoint);
      if (show_progress(f.progress))
        std::fprintf(stderr, "run %s: resuming from step %d of %s\n", c.controller.c_str(), resume->next_step,
                     f.checkpoint.c_str());
    }
    save = [&, settings_json](const EpisodeCheckpoint& cp) {
      if (cp.next_step % f.checkpoint_every == 0 || cp.next_step == c.steps)
        write_file_atomically(f.checkpoint, [&](std::ostream& out) {
          json j = checkpoint_to_json(cp, settings_json);
          j["provenance"] = output_provenance(implementation, c.seed);
          out << j.dump() << '\n';
        });
    };
  }
  const EpisodeResult e = find_implementation(implementation)
                              .run_episode(*system, settings, progress_printer(show_progress(f.progress), "run " + c.controller),
                                           resume ? &*resume : nullptr, save);
  if (!f.trajectory.empty())
    write_file_atomically(f.trajectory, [&](std::ostream& out) {
      out << csv_provenance(implementation, c.seed);
      write_episode_csv(out, *system, e, c.dt);
    });
  if (f.as_json) {
    json s = episode_record(*system, c.controller, c.law, e);
    s["settings"] = to_json(c);
    s["provenance"] = output_provenance(implementation, c.seed);
    std::cout << s.dump(2) << '\n';
  } else {
    print_episode(*system, c, e);
  }
  return e.aborted ? 1 : 0;
}

}  // namespace

Command add_run_command(CLI::App& app) {
  auto f = std::make_shared<RunFlags>();
  auto* cmd = app.add_subcommand("run", "one closed-loop episode of Algorithm 1");
  add_controller_flags(cmd, f->settings);
  cmd->add_option("--trajectory", f->trajectory, "write states, controls and the true noise per step (CSV)");
  cmd->add_flag("--json", f->as_json, "print the summary as JSON");
  cmd->add_flag("--progress", f->progress, "print progress to stderr (default when stderr is a terminal)");
  cmd->add_option("--checkpoint", f->checkpoint, "JSON file: saved every --checkpoint-every steps, resumed from if present");
  cmd->add_option("--checkpoint-every", f->checkpoint_every, "control steps between checkpoints (default 25)");
  return {cmd, [f] { return run(*f); }};
}

}  // namespace mppi_jump::cli
