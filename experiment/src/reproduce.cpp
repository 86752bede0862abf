#include "mppi_jump/experiment/reproduce.hpp"

#include <unistd.h>

#include <filesystem>

#include "mppi_jump/experiment/figures.hpp"
#include "mppi_jump/experiment/merge.hpp"
#include "mppi_jump/experiment/progress.hpp"
#include "mppi_jump/experiment/records.hpp"
#include "mppi_jump/experiment/report.hpp"
#include "mppi_jump/experiment/results_folder.hpp"
#include "mppi_jump/experiment/schedule.hpp"
#include "mppi_jump/experiment/shard.hpp"
#include "mppi_jump/validation.hpp"

namespace mppi_jump::experiment {

namespace fs = std::filesystem;

namespace {

// The experiment files given, or else the shipped experiments the targets name. Two experiments
// of one name would share a folder: refused.
std::vector<Experiment> load_experiments(const ReproduceOptions& o, const std::vector<std::string>& tables) {
  std::vector<Experiment> experiments;
  if (!o.experiment_files.empty())
    for (const auto& f : o.experiment_files) experiments.push_back(read_experiment_file(f, o.trials));
  else
    for (const auto& t : tables) experiments.push_back(experiment_with_trials(shipped_experiment(t), o.trials));
  for (std::size_t i = 0; i < experiments.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (experiments[i].name == experiments[j].name)
        throw InvalidSetting("experiment", "two files name the experiment " + engine::quote_input(experiments[i].name) +
                                               " (they would share one folder): give each once");
  return experiments;
}

}  // namespace

int run_reproduce(const ReproduceOptions& o) {
  if (o.targets.empty()) throw InvalidSetting("target", "name table1, table2, figures, all or merge");
  if (o.trials < 0 || o.trials > 1000000) throw InvalidSetting("trials", "must be in 1..1000000");
  const Shard shard = parse_shard(o.shard);
  const fs::path out = o.out;
  Progress progress;
  progress.tty = ::isatty(STDERR_FILENO);

  std::vector<std::string> tables;
  bool figures = false, merge = false;
  for (const auto& t : o.targets) {
    if (t == "table1" || t == "table2") tables.push_back(t);
    else if (t == "all") tables = {"table1", "table2"}, figures = true;
    else if (t == "figures") figures = true;
    else if (t == "merge") merge = true;
    else throw InvalidSetting("target", "must be table1, table2, figures, all or merge (got " + engine::quote_input(t) + ")");
  }
  if (!o.experiment_files.empty()) {
    if (tables.size() > 1 || figures)
      throw InvalidSetting("experiment", "runs the experiment files given: give one target, table1");
    if (tables.empty() && !merge) tables = {"table1"};
  }
  if (merge) {
    if (o.merge_from.empty()) throw InvalidSetting("from", "merge needs the shard folders (--from DIR, repeated)");
    if (shard.count > 1) throw InvalidSetting("shard", "merge joins shards; it is not one");
    const auto names = merge_shards(o.merge_from, out, o.trials, progress);
    if (o.draw && names.count("table1") && names.count("table2")) draw_figures(out);
    return 0;
  }

  // Check everything before any work: experiments, folders.
  const std::vector<Experiment> experiments = load_experiments(o, tables);
  if (o.calibration_only && (shard.count > 1 || figures))
    throw InvalidSetting("calibration-only", "runs the calibration alone: give no --shard and no figures target");
  std::vector<std::vector<nlohmann::json>> imported(experiments.size());
  if (!o.calibration_from.empty())
    for (std::size_t i = 0; i < experiments.size(); ++i)
      imported[i] = calibration_to_import(experiments[i], out / experiments[i].name,
                                          fs::path(o.calibration_from) / experiments[i].name);
  for (const auto& e : experiments) claim_folder(out / e.name, manifest_of(e, shard));
  for (std::size_t i = 0; i < experiments.size(); ++i)
    for (const auto& r : imported[i]) append_record(out / experiments[i].name / "calibration.jsonl", r);
  // The study's whole work, counted before any runs (what the folders hold already is not work).
  long study = 0;
  for (const auto& e : experiments) study += count_jobs(e, load_folder(out / e.name, true), shard, o.calibration_only);
  progress.start_study(study, static_cast<int>(experiments.size()));
  if (experiments.size() > 1)
    progress.line("[study] " + std::to_string(experiments.size()) + " experiments into " + out.string() + ": " +
                  std::to_string(study) + " episodes to run");
  for (const auto& e : experiments) {
    const Folder folder = run_experiment(e, out / e.name, shard, progress, o.calibration_only);
    if (o.calibration_only) {
      std::string line = "[" + e.name + "] calibration in " + (out / e.name).string();
      line += "; each shard reuses it with --calibration-from ";
      line += out.string();
      progress.line(line);
    } else if (shard.count == 1) {
      write_report(e, out / e.name, folder.done);
      write_provenance(out / e.name, {out / e.name});
      progress.line("[" + e.name + "] wrote " + (out / e.name / "report.md").string());
    } else {
      progress.line("[" + e.name + "] shard " + o.shard + " finished; join the shards with `mppi-jump reproduce merge`");
    }
  }
  if (figures && shard.count == 1) {
    for (const char* name : {"table1", "table2"})
      if (!fs::exists(out / name / "report.md"))
        throw InvalidSetting("figures", "'" + (out / name / "report.md").string() +
                                            "' is missing: run `mppi-jump reproduce table1 table2` (or all) first");
    if (o.draw) draw_figures(out);
  }
  return 0;
}

}  // namespace mppi_jump::experiment
