// mppi-jump compare: new (jump-aware) against old (Gaussian-only) on the same disturbances,
// trial by trial, resumable from its results file; the paired statistics.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "cli.hpp"
#include "mppi_jump/engine/files.hpp"
#include "mppi_jump/engine/provenance.hpp"

namespace mppi_jump::cli {

using namespace mppi_jump::engine;
using nlohmann::json;

namespace {

struct CompareFlags {
  SettingFlags settings;
  int trials = 1;
  std::string results;
  bool as_json = false, progress = false;
};

int run(const CompareFlags& f) {
  require_compare_trials(f.trials);
  Config base = resolve_config(f.settings);
  const auto system = make_system(base);
  base.controller = "new";
  make_mpc_settings(base, *system);  // validate everything before any work
  const std::string& implementation = f.settings.implementation;
  check_memory(*system, base, false, false, implementation == "reference");
  require_writable_output("results", f.results);
  const Implementation& chosen = find_implementation(implementation);

  // Resume: the results file holds the settings and every finished (trial, controller).
  const json settings_json = to_json(base);
  json finished = json::array();
  std::error_code exists_error;
  if (!f.results.empty() && std::filesystem::exists(f.results, exists_error))
    finished = compare_trials_from_json(read_json_file(f.results, "results"), settings_json, f.results);
  auto save = [&](const json& records) {
    if (f.results.empty()) return;
    write_file_atomically(f.results, [&](std::ostream& out) {
      json saved = results_to_json({{"format", kCompareResultsFormat}, {"settings", settings_json}, {"trials", records}});
      saved["provenance"] = output_provenance(implementation, base.seed);  // of the last writer
      out << saved.dump(1) << '\n';
    });
  };
  const bool show = show_progress(f.progress);
  const int trials = f.trials;
  auto progress = [&](int trial, const std::string& controller) {
    return progress_printer(show, "trial " + std::to_string(trial + 1) + "/" + std::to_string(trials) + " " + controller);
  };
  const CompareOutcome r = compare_controllers(base, *system, chosen, trials, finished, save, progress);

  if (f.as_json) {
    json out = {{"settings", settings_json},
                {"trials", trials},
                {"new", {{"successes", r.success_new}, {"wilson95", {r.wilson_new.first, r.wilson_new.second}},
                         {"mean_running_cost", r.mean_cost_new}}},
                {"old", {{"successes", r.success_old}, {"wilson95", {r.wilson_old.first, r.wilson_old.second}},
                         {"mean_running_cost", r.mean_cost_old}}},
                {"only_new_succeeded", r.only_new},
                {"only_old_succeeded", r.only_old},
                {"mcnemar_exact_p", r.mcnemar_p},
                {"episodes", r.records},
                {"provenance", output_provenance(implementation, base.seed)}};
    std::cout << out.dump(2) << '\n';
  } else {
    std::printf("%s, law %s, %d trial(s) on the same disturbances (nu %g, sigma_j %s, %s jumps)\n",
                base.system.c_str(), base.law.c_str(), trials, base.nu, settings_json["sigma_j"].dump().c_str(),
                base.jump_scaling.c_str());
    std::printf("  %-22s %-14s %-18s %s\n", "controller", "successes", "95% Wilson", "mean running cost");
    std::printf("  %-22s %3d/%-10d [%.2f, %.2f]       %.6g\n", "new (jump-aware)", r.success_new, trials,
                r.wilson_new.first, r.wilson_new.second, r.mean_cost_new);
    std::printf("  %-22s %3d/%-10d [%.2f, %.2f]       %.6g\n", "old (Gaussian-only)", r.success_old, trials,
                r.wilson_old.first, r.wilson_old.second, r.mean_cost_old);
    std::printf("  discordant trials: only new %d, only old %d; exact McNemar p = %.3g\n", r.only_new, r.only_old,
                r.mcnemar_p);
    if (trials == 1) {
      std::printf("  (one trial is an anecdote; --trials K gives rates and the paired test)\n");
      for (const auto& t : r.records)
        std::printf("  %s: %s\n", t["controller"].get<std::string>().c_str(), t["outcome"].get<std::string>().c_str());
    }
  }
  return r.aborted_any ? 1 : 0;
}

}  // namespace

Command add_compare_command(CLI::App& app) {
  auto f = std::make_shared<CompareFlags>();
  auto* cmd = app.add_subcommand("compare", "new (jump-aware) against old (Gaussian-only) on the same disturbances");
  add_controller_flags(cmd, f->settings);
  cmd->add_option("--trials", f->trials, "independent trials (each its own disturbances)");
  cmd->add_option("--results", f->results, "JSON file of finished trials: written after each, resumed from");
  cmd->add_flag("--json", f->as_json, "print the comparison as JSON");
  cmd->add_flag("--progress", f->progress, "print progress to stderr (default when stderr is a terminal)");
  return {cmd, [f] { return run(*f); }};
}

}  // namespace mppi_jump::cli
