#pragma once
// What the program's commands share: the settings flags (from the engine's one table), the
// implementation flag, progress lines and number formatting. Each command is one file
// (app/command_<name>.cpp) that parses its flags, calls the engine and renders the result.
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "mppi_jump/engine/operations.hpp"
#include "mppi_jump/engine/settings.hpp"
#include "mppi_jump/validation.hpp"

namespace mppi_jump::cli {

// Every settings flag is read as text, so that errors are ours and name the field.
struct SettingFlags {
  std::map<std::string, std::string> values;  // field -> text, for flags given
  std::string config_file;
  std::vector<std::pair<std::string, CLI::Option*>> options;
  // reference/ or optimized/ (engine::implementations()); optimized/ is the default
  // (docs/performance.md: 40-50 times faster on 2 cores).
  std::string implementation = "optimized";

  void add(CLI::App* cmd, const std::string& flag, const std::string& help);
  bool given(const std::string& field) const;
};

// --config and the model's setting flags (and the controller's, and --implementation).
void add_model_flags(CLI::App* cmd, SettingFlags& flags);
void add_controller_flags(CLI::App* cmd, SettingFlags& flags);

// System defaults, then the JSON file, then the flags.
engine::Config resolve_config(const SettingFlags& flags);

// Progress on stderr: when asked, or by default when stderr is a terminal.
bool show_progress(bool flag);
ProgressCallback progress_printer(bool enabled, const std::string& label);

// "1, 2.5, -3" (%.6g each).
std::string vector_text(const Vector& v);

// A command: its subcommand, and what runs (returning the exit status) when it was chosen.
struct Command {
  CLI::App* cli = nullptr;
  std::function<int()> run;
};
Command add_run_command(CLI::App& app);
Command add_compare_command(CLI::App& app);
Command add_simulate_command(CLI::App& app);
Command add_sample_command(CLI::App& app);
Command add_update_command(CLI::App& app);
Command add_bench_command(CLI::App& app);
Command add_reproduce_command(CLI::App& app);

}  // namespace mppi_jump::cli
