#include "cli.hpp"

#include <unistd.h>

#include <cstdio>

#include "mppi_jump/engine/files.hpp"

namespace mppi_jump::cli {

using nlohmann::json;

void SettingFlags::add(CLI::App* cmd, const std::string& flag, const std::string& help) {
  std::string field = flag;
  for (char& ch : field)
    if (ch == '-') ch = '_';
  auto* opt = cmd->add_option("--" + flag, values[field], help);
  options.emplace_back(field, opt);
}

bool SettingFlags::given(const std::string& field) const {
  for (const auto& [f, o] : options)
    if (f == field) return o->count() > 0;
  return false;
}

namespace {
void add_setting_flags(CLI::App* cmd, SettingFlags& f, bool controller) {
  cmd->add_option("--config", f.config_file, "JSON file of settings (flags win over it)");
  for (const engine::SettingField& field : engine::setting_fields())
    if (field.group == engine::SettingGroup::model || controller) {
      std::string flag = field.key;
      for (char& ch : flag)
        if (ch == '_') ch = '-';
      f.add(cmd, flag, field.help);
    }
  if (controller)
    cmd->add_option("--implementation", f.implementation,
                    "optimized (batched SIMD kernels, OpenMP threads; default) | reference (serial) | lockstep (serial, all "
                    "samples stepped together); bit-identical results");
}
}  // namespace

void add_model_flags(CLI::App* cmd, SettingFlags& f) { add_setting_flags(cmd, f, false); }
void add_controller_flags(CLI::App* cmd, SettingFlags& f) { add_setting_flags(cmd, f, true); }

engine::Config resolve_config(const SettingFlags& f) {
  json file = json::object();
  if (!f.config_file.empty()) {
    engine::require_size_at_most("config", f.config_file, engine::kSettingsFileLimit, "a config file");
    file = engine::read_json_file(f.config_file);
  }
  engine::Config c = engine::config_from_json(file, f.given("system") ? f.values.at("system") : std::string());
  for (const engine::SettingField& field : engine::setting_fields())
    if (field.key != std::string("system") && f.given(field.key))
      engine::apply_text(c, field, f.values.at(field.key));
  engine::check_choices(c);
  return c;
}

bool show_progress(bool flag) { return flag || ::isatty(STDERR_FILENO); }

ProgressCallback progress_printer(bool enabled, const std::string& label) {
  if (!enabled) return {};
  return [label](int step, int steps, const Vector&) {
    const int every = std::max(1, steps / 10);
    if (step % every == 0 || step == steps) std::fprintf(stderr, "%s: step %d/%d\n", label.c_str(), step, steps);
  };
}

std::string vector_text(const Vector& v) {
  std::string s;
  char buffer[32];
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    std::snprintf(buffer, sizeof buffer, "%s%.6g", i ? ", " : "", v[i]);
    s += buffer;
  }
  return s;
}

}  // namespace mppi_jump::cli
