// mppi-jump reproduce: Section VI's Tables I-II and Figures 1-6 (the experiment library).
#include <memory>

#include "cli.hpp"
#include "mppi_jump/experiment/reproduce.hpp"

namespace mppi_jump::cli {

Command add_reproduce_command(CLI::App& app) {
  auto f = std::make_shared<experiment::ReproduceOptions>();
  auto* cmd = app.add_subcommand("reproduce", "Section VI: Tables I-II and Figures 1-6, with a report");
  cmd->add_option("target", f->targets,
                        "table1 | table2 | figures | all | merge (several may be given)")->required();
  cmd->add_option("--out", f->out, "results folder (default reproduction/); rerun to resume");
  cmd->add_option("--trials", f->trials, "trials per row and controller (default: the experiment's, 100)");
  cmd->add_option("--shard", f->shard, "i/n: run the i-th of n deterministic slices of the trials");
  cmd->add_option("--from", f->merge_from, "merge: a shard's --out folder (repeat for each)");
  cmd->add_option("--experiment", f->experiment_files,
                  "run this experiment file instead of the shipped table (see experiments/); several files "
                  "(listed after the target, or the option repeated) run one after the other, each into "
                  "--out/<its name>");
  cmd->add_flag("!--no-figures", f->draw, "write the figure data but do not draw them");
  cmd->add_flag("--calibration-only", f->calibration_only,
                "run the calibration alone and stop (then give its --out to each shard as --calibration-from)");
  cmd->add_option("--calibration-from", f->calibration_from,
                  "reuse the complete calibration in this --out folder (of a --calibration-only run or any shard) "
                  "instead of running it again");

  return {cmd, [f] { return experiment::run_reproduce(*f); }};
}

}  // namespace mppi_jump::cli
