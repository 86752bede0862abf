// mppi-jump: the command-line program of the reference implementation.
//   run       one closed-loop episode (Algorithm 1)
//   compare   the new (jump-aware) and old (Gaussian-only) controllers on the same disturbances
//   simulate  open-loop rollout of a control sequence read from CSV
//   sample    the raw noise streams, for testing them in another tool
//   update    one optimisation iteration, with a full trace
//   bench     reference/ against optimized/ at the paper's sizes (ns per sample-step)
//   reproduce Section VI: Tables I-II, Figures 1-6 (resumable, shardable)
// Exit status: 0 success, 1 numerical failure, 2 bad input.
#include <CLI/CLI.hpp>
#include <boost/math/distributions/binomial.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <unistd.h>

#include "mppi_jump/engine/benchmark.hpp"
#include "mppi_jump/engine/settings.hpp"
#include "mppi_jump/dynamics.hpp"
#include "mppi_jump/noise.hpp"
#include "mppi_jump/optimized/mpc.hpp"
#include "mppi_jump/validation.hpp"
#include "mppi_jump/engine/files.hpp"
#include "mppi_jump/engine/provenance.hpp"
#include "mppi_jump/experiment/reproduce.hpp"
#include "mppi_jump/engine/statistics.hpp"

using namespace mppi_jump;
using namespace mppi_jump::engine;
using namespace mppi_jump::experiment;
using nlohmann::json;

namespace {

// Every settings flag is read as text, so that errors are ours and name the field.
struct SettingFlags {
  std::map<std::string, std::string> values;  // field -> text, for flags given
  std::string config_file;
  std::vector<std::pair<std::string, CLI::Option*>> options;

  void add(CLI::App* cmd, const std::string& flag, const std::string& help) {
    std::string field = flag;
    for (char& ch : field)
      if (ch == '-') ch = '_';
    auto* opt = cmd->add_option("--" + flag, values[field], help);
    options.emplace_back(field, opt);
  }
  bool given(const std::string& field) const {
    for (const auto& [f, o] : options)
      if (f == field) return o->count() > 0;
    return false;
  }
};

// reference/ or optimized/: the same numbers bit for bit (tests/crosscheck), so the choice is
// not part of the settings that results and checkpoints are keyed by. optimized/ is the default
// (docs/performance.md: 40-50 times faster on 2 cores).
std::string implementation = "optimized";

// The settings flags of a command: the model's (and the controller's), from the one table.
void add_setting_flags(CLI::App* cmd, SettingFlags& f, bool controller) {
  cmd->add_option("--config", f.config_file, "JSON file of settings (flags win over it)");
  for (const SettingField& field : setting_fields())
    if (field.group == SettingGroup::model || controller) {
      std::string flag = field.key;
      for (char& ch : flag)
        if (ch == '_') ch = '-';
      f.add(cmd, flag, field.help);
    }
  if (controller)
    cmd->add_option("--implementation", implementation,
                    "optimized (batched SIMD kernels, OpenMP threads; default) | reference (serial); bit-identical results");
}
void add_model_flags(CLI::App* cmd, SettingFlags& f) { add_setting_flags(cmd, f, false); }
void add_controller_flags(CLI::App* cmd, SettingFlags& f) { add_setting_flags(cmd, f, true); }

// System defaults, then the JSON file, then the flags.
Config resolve_config(const SettingFlags& f) {
  json file = json::object();
  if (!f.config_file.empty()) {
    require_size_at_most("config", f.config_file, kSettingsFileLimit, "a config file");
    file = read_json_file(f.config_file);
  }
  Config c = config_from_json(file, f.given("system") ? f.values.at("system") : std::string());
  for (const SettingField& field : setting_fields())
    if (field.key != std::string("system") && f.given(field.key)) apply_text(c, field, f.values.at(field.key));
  check_choices(c);
  return c;
}

void check_implementation() {
  if (implementation != "reference" && implementation != "optimized")
    throw InvalidSetting("implementation", "must be reference or optimized (got " + quote_input(implementation) + ")");
}


EpisodeResult run_episode(const System& system, const MpcSettings& settings, const ProgressCallback& progress,
                          const EpisodeCheckpoint* resume = nullptr, const CheckpointCallback& checkpoint = {}) {
  check_implementation();
  return implementation == "reference"
             ? reference::run_episode(system, settings, progress, resume, checkpoint)
             : optimized::run_episode(system, settings, progress, resume, checkpoint);
}

bool show_progress(bool flag) { return flag || ::isatty(STDERR_FILENO); }

ProgressCallback progress_printer(bool enabled, const std::string& label) {
  if (!enabled) return {};
  return [label](int step, int steps, const Vector&) {
    const int every = std::max(1, steps / 10);
    if (step % every == 0 || step == steps)
      std::fprintf(stderr, "%s: step %d/%d\n", label.c_str(), step, steps);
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

json episode_summary(const System& system, const Config& c, const EpisodeResult& e) {
  int jumps = 0;
  for (char j : e.true_jumps) jumps += j;
  const Vector final_state = e.states.col(e.states.cols() - 1);
  return {{"system", system.name()},
          {"controller", c.controller},
          {"law", c.law},
          {"success", e.outcome.success},
          {"outcome", e.outcome.reason},
          {"steps_executed", e.controls.cols()},
          {"final_state", std::vector<double>(final_state.data(), final_state.data() + final_state.size())},
          {"running_cost", e.running_cost},
          {"true_jumps", jumps},
          {"nonfinite_samples", e.nonfinite_samples},
          {"min_effective_sample_size", e.min_effective_sample_size},
          {"median_effective_sample_size", median(e.effective_sample_sizes)},
          {"aborted", e.aborted}};
}

void print_episode(const System& system, const Config& c, const EpisodeResult& e) {
  const json s = episode_summary(system, c, e);
  std::printf("%s, controller %s, law %s: %s (%s)\n", system.name().c_str(), c.controller.c_str(),
              c.law.c_str(), e.outcome.success ? "success" : "failure", e.outcome.reason.c_str());
  std::printf("  final state      %s\n", vector_text(e.states.col(e.states.cols() - 1)).c_str());
  std::printf("  running cost     %.6g over %lld steps\n", e.running_cost,
              static_cast<long long>(e.controls.cols()));
  std::printf("  true-system jumps %d, non-finite samples %lld, effective sample size min %.1f, median %.1f\n",
              s["true_jumps"].get<int>(), e.nonfinite_samples, e.min_effective_sample_size,
              s["median_effective_sample_size"].get<double>());
}

int command_run(const SettingFlags& f, const std::string& trajectory, bool as_json, bool progress,
                const std::string& checkpoint_path, int checkpoint_every) {
  if (checkpoint_every < 1)
    throw InvalidSetting("checkpoint_every", "must be >= 1 (got " + std::to_string(checkpoint_every) + ")");
  const Config c = resolve_config(f);
  const auto system = make_system(c.system);
  const MpcSettings settings = make_mpc_settings(c, *system);
  check_memory(*system, c, false, false, implementation == "reference");
  require_writable_output("trajectory", trajectory);
  require_writable_output("checkpoint", checkpoint_path);
  // Resume: the checkpoint holds the settings and the episode up to its next step.
  std::optional<EpisodeCheckpoint> resume;
  CheckpointCallback save;
  if (!checkpoint_path.empty()) {
    const json settings_json = to_json(c);
    // Present (even if unreadable: it is refused, not overwritten) or absent (a fresh start).
    std::error_code ec;
    if (std::filesystem::exists(checkpoint_path, ec)) {
      resume = checkpoint_from_json(read_json_file(checkpoint_path, "checkpoint"), settings_json, *system, c.steps,
                                    c.horizon, c.iterations, checkpoint_path);
      if (show_progress(progress))
        std::fprintf(stderr, "run %s: resuming from step %d of %s\n", c.controller.c_str(),
                     resume->next_step, checkpoint_path.c_str());
    }
    save = [&, settings_json](const EpisodeCheckpoint& cp) {
      if (cp.next_step % checkpoint_every == 0 || cp.next_step == c.steps)
        write_file_atomically(checkpoint_path, [&](std::ostream& out) {
          json j = checkpoint_to_json(cp, settings_json);
          j["provenance"] = output_provenance(implementation, c.seed);
          out << j.dump() << '\n';
        });
    };
  }
  const EpisodeResult e = run_episode(
      *system, settings, progress_printer(show_progress(progress), "run " + c.controller),
      resume ? &*resume : nullptr, save);
  if (!trajectory.empty())
    write_file_atomically(trajectory, [&](std::ostream& out) {
      out << csv_provenance(implementation, c.seed);
      write_episode_csv(out, *system, e, c.dt);
    });
  if (as_json) {
    json s = episode_summary(*system, c, e);
    s["settings"] = to_json(c);
    s["provenance"] = output_provenance(implementation, c.seed);
    std::cout << s.dump(2) << '\n';
  } else {
    print_episode(*system, c, e);
  }
  return e.aborted ? 1 : 0;
}


int command_compare(const SettingFlags& f, int trials, const std::string& results_path,
                    bool as_json, bool progress) {
  if (trials < 1 || trials > 1000000)
    throw InvalidSetting("trials", "must be in 1..1000000 (got " + std::to_string(trials) + ")");
  Config base = resolve_config(f);
  const auto system = make_system(base.system);
  base.controller = "new";
  make_mpc_settings(base, *system);  // validate everything before any work
  check_memory(*system, base, false, false, implementation == "reference");
  require_writable_output("results", results_path);

  // Resume: the results file holds the settings and every finished (trial, controller).
  json record = {{"format", kCompareResultsFormat}, {"settings", to_json(base)}, {"trials", json::array()}};
  std::error_code exists_error;
  if (!results_path.empty() && std::filesystem::exists(results_path, exists_error)) {
    record["trials"] = compare_trials_from_json(read_json_file(results_path, "results"), record["settings"],
                                                results_path);
  }
  auto finished = [&](int trial, const std::string& controller) {
    return find_compare_trial(record["trials"], trial, controller);
  };

  const bool show = show_progress(progress);
  bool aborted_any = false;
  for (int trial = 0; trial < trials; ++trial) {
    for (const std::string controller : {"new", "old"}) {
      if (finished(trial, controller)) continue;
      Config c = base;
      c.controller = controller;
      const MpcSettings settings = make_mpc_settings(c, *system, trial);
      const EpisodeResult e = run_episode(
          *system, settings,
          progress_printer(show, "trial " + std::to_string(trial + 1) + "/" + std::to_string(trials) + " " + controller));
      aborted_any |= e.aborted;
      json s = episode_summary(*system, c, e);
      s["trial"] = trial;
      record["trials"].push_back(s);
      if (!results_path.empty())
        write_file_atomically(results_path, [&](std::ostream& out) {
          json saved = results_to_json(record);
          saved["provenance"] = output_provenance(implementation, base.seed);  // of the last writer
          out << saved.dump(1) << '\n';
        });
    }
  }

  // Paired comparison over trials 0..trials−1.
  const PairedSummary summary = paired_summary(record["trials"], trials);
  const int success_new = summary.success_new, success_old = summary.success_old, only_new = summary.only_new,
            only_old = summary.only_old;
  const double cost_new = summary.mean_cost_new, cost_old = summary.mean_cost_old;
  const double p = mcnemar_p_value(only_new, only_old);
  const auto ci_new = wilson_interval(success_new, trials), ci_old = wilson_interval(success_old, trials);
  if (as_json) {
    json out = {{"settings", to_json(base)},
                {"trials", trials},
                {"new", {{"successes", success_new}, {"wilson95", {ci_new.first, ci_new.second}}, {"mean_running_cost", cost_new}}},
                {"old", {{"successes", success_old}, {"wilson95", {ci_old.first, ci_old.second}}, {"mean_running_cost", cost_old}}},
                {"only_new_succeeded", only_new},
                {"only_old_succeeded", only_old},
                {"mcnemar_exact_p", p},
                {"episodes", record["trials"]},
                {"provenance", output_provenance(implementation, base.seed)}};
    std::cout << out.dump(2) << '\n';
  } else {
    std::printf("%s, law %s, %d trial(s) on the same disturbances (nu %g, sigma_j %s, %s jumps)\n",
                base.system.c_str(), base.law.c_str(), trials, base.nu,
                to_json(base)["sigma_j"].dump().c_str(), base.jump_scaling.c_str());
    std::printf("  %-22s %-14s %-18s %s\n", "controller", "successes", "95% Wilson", "mean running cost");
    std::printf("  %-22s %3d/%-10d [%.2f, %.2f]       %.6g\n", "new (jump-aware)", success_new, trials,
                ci_new.first, ci_new.second, cost_new);
    std::printf("  %-22s %3d/%-10d [%.2f, %.2f]       %.6g\n", "old (Gaussian-only)", success_old, trials,
                ci_old.first, ci_old.second, cost_old);
    std::printf("  discordant trials: only new %d, only old %d; exact McNemar p = %.3g\n", only_new,
                only_old, p);
    if (trials == 1) {
      std::printf("  (one trial is an anecdote; --trials K gives rates and the paired test)\n");
      for (const auto& t : record["trials"])
        std::printf("  %s: %s\n", t["controller"].get<std::string>().c_str(),
                    t["outcome"].get<std::string>().c_str());
    }
  }
  return aborted_any ? 1 : 0;
}

int command_simulate(const SettingFlags& f, const std::string& controls_path, const std::string& noise,
                     const std::string& output) {
  if (noise != "on" && noise != "off") throw InvalidSetting("noise", "must be on or off (got " + quote_input(noise) + ")");
  require_output_named("output", output);
  const Config c = resolve_config(f);
  const auto system = make_system(c.system);
  std::vector<std::string> header;
  const Matrix rows = read_numeric_csv(controls_path, &header);
  if (rows.cols() != system->control_dim())
    throw InvalidSetting("controls file", "must have " + std::to_string(system->control_dim()) +
                                              " columns for " + system->name() + " (got " +
                                              std::to_string(rows.cols()) + ")");
  if (rows.rows() == 0)
    throw InvalidSetting("controls file", "'" + controls_path + "' has a header but no rows (one row per step, at least one)");
  Config with_noise = c;
  if (c.horizon < 1) with_noise.horizon = 1;
  const MpcSettings settings = make_mpc_settings(with_noise, *system);
  TrueNoiseSettings world = settings.true_noise;
  if (noise == "off") {
    world.sigma_d.setZero();
    world.jump_rate = 0;
  }
  const NoiseSource source = reference::true_noise_source(*system, world, c.dt);
  EpisodeResult e;
  const Eigen::Index T = rows.rows();
  e.states.resize(system->state_dim(), T + 1);
  e.controls = rows.transpose();
  e.true_diffusion.resize(system->diffusion_dim(), T);
  e.true_marks.resize(system->jump_dim(), T);
  e.true_jumps.assign(T, 0);
  Vector x = settings.initial_state.size() ? settings.initial_state : system->default_initial_state();
  e.states.col(0) = x;
  for (Eigen::Index t = 0; t < T; ++t) {
    const StepNoise n = reference::draw_step_noise(source, 0, 0, t);
    x = reference::euler_maruyama_jump_step(*system, x, e.controls.col(t), n, c.dt, world.jump_scaling);
    e.states.col(t + 1) = x;
    e.true_diffusion.col(t) = n.diffusion;
    e.true_jumps[t] = n.jump;
    e.true_marks.col(t) = n.mark;
  }
  write_file_atomically(output, [&](std::ostream& out) {
    out << csv_provenance("reference", c.seed);  // simulate always steps with the reference
    write_episode_csv(out, *system, e, c.dt);
  });
  std::printf("simulated %lld steps of %s, noise %s; final state %s; wrote %s\n",
              static_cast<long long>(T), system->name().c_str(), noise.c_str(),
              vector_text(x).c_str(), output.c_str());
  return x.allFinite() ? 0 : 1;
}

int command_sample(const SettingFlags& f, const std::string& iteration_text, const std::string& stream,
                   const std::string& output) {
  if (stream != "sampling" && stream != "true")  // before the settings: the battery's order
    throw InvalidSetting("stream", "must be sampling or true (got " + quote_input(stream) + ")");
  const unsigned long long iteration = parse_iteration(iteration_text);
  require_output_named("output", output);
  const Config c = resolve_config(f);
  const auto system = make_system(c.system);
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
    for (int m = 0; m < s.samples; ++m)
      for (int i = 0; i < s.steps; ++i) {
        const StepNoise n = reference::draw_step_noise(s.source, iteration, m, i);
        out << m << ',' << i;
        for (Eigen::Index k = 0; k < n.diffusion.size(); ++k) out << ',' << n.diffusion[k];
        out << ',' << int(n.jump);
        for (Eigen::Index k = 0; k < n.mark.size(); ++k) out << ',' << n.mark[k];
        out << '\n';
      }
  });
  std::printf("wrote %d sample(s) x %d steps of the %s noise (seed %llu, iteration %llu, %s, jumps %s) to %s\n",
              s.samples, s.steps, stream.c_str(), c.seed, iteration,
              stream == "true" ? "Sigma_D" : "c*Sigma_D", s.jumps ? "on" : "off", output.c_str());
  return 0;
}

json matrix_json(const Matrix& m) {
  json rows = json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    json row = json::array();
    for (Eigen::Index j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
    rows.push_back(row);
  }
  return rows;
}

int command_update(const SettingFlags& f, const std::string& controls_path,
                   const std::string& iteration_text, const std::string& trace, const std::string& output) {
  const unsigned long long iteration = parse_iteration(iteration_text);
  const Config c = resolve_config(f);
  const auto system = make_system(c.system);
  MpcSettings settings = make_mpc_settings(c, *system);
  check_memory(*system, c, true, !trace.empty(), implementation == "reference");
  require_writable_output("trace", trace);
  require_writable_output("output", output);
  ControlSequence U = system->control_init().replicate(1, c.horizon);
  if (!controls_path.empty()) {
    const Matrix rows = read_numeric_csv(controls_path);
    if (rows.cols() != system->control_dim() || rows.rows() != c.horizon)
      throw InvalidSetting("controls file", "must have horizon (" + std::to_string(c.horizon) + ") rows and " +
                                                std::to_string(system->control_dim()) + " columns (got " +
                                                std::to_string(rows.rows()) + "x" + std::to_string(rows.cols()) + ")");
    U = rows.transpose();
  }
  const Vector x = start_state(settings, *system);
  const reference::Sampler sampler = controller_sampler(settings, *system);
  check_implementation();
  const IterationResult r = (implementation == "reference" ? reference::optimize_control_sequence
                                                             : optimized::optimize_control_sequence)(
      *system, sampler, settings.law, settings.step_size.at(static_cast<long long>(iteration)), x, U, iteration);
  const auto& d = r.weights.diagnostics;
  Vector importance_costs(static_cast<Eigen::Index>(r.samples.size()));
  for (std::size_t m = 0; m < r.samples.size(); ++m)
    importance_costs[static_cast<Eigen::Index>(m)] = r.samples[m].importance_cost;
  if (!trace.empty())
    write_file_atomically(trace, [&](std::ostream& out) {
      json samples = json::array();
      for (std::size_t m = 0; m < r.samples.size(); ++m) {
        const SampleRollout& s = r.samples[m];
        samples.push_back({{"sample", m},
                           {"state_cost", s.state_cost},
                           {"importance_cost", s.importance_cost},
                           {"weight", r.weights.weights[static_cast<Eigen::Index>(m)]},
                           {"jumps", std::vector<int>(s.jumps.begin(), s.jumps.end())},
                           {"noise", matrix_json(s.noise.transpose())},
                           {"marks", matrix_json(s.marks.transpose())},
                           {"perturbation", matrix_json(s.perturbation.transpose())}});
      }
      json j = {{"settings", to_json(c)},
                {"iteration", iteration},
                {"initial_state", std::vector<double>(x.data(), x.data() + x.size())},
                {"controls_before", matrix_json(U.transpose())},
                {"controls_after", matrix_json(r.controls.transpose())},
                {"diagnostics", {{"nonfinite_costs", d.nonfinite_costs}, {"infinite_costs", d.infinite_costs},
                                 {"min_cost", d.min_cost}, {"effective_sample_size", d.effective_sample_size},
                                 // Eq. (5) by importance sampling from S̃ (either law: F is a
                                 // property of the state, not of the update), with E3's c^{p/2}.
                                 {"free_energy_estimate",
                                  reference::importance_sampled_free_energy(importance_costs, c.lambda, c.exploration,
                                                                            c.horizon, system->diffusion_dim())}}},
                {"samples", samples},
                {"provenance", output_provenance(implementation, c.seed)}};
      out << j.dump() << '\n';
    });
  if (!output.empty())
    write_file_atomically(output, [&](std::ostream& out) {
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
              d.nonfinite_costs, vector_text(U.col(0)).c_str(), vector_text(r.controls.col(0)).c_str());
  return 0;
}

// Every message is one line: control characters (also from input echoed in it) are escaped, and
// a message that would still be long is cut (the field and what is allowed come first).
void print_error(const char* kind, const std::string& message) {
  std::string text;
  for (const char ch : message) {
    if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7F) {
      char b[8];
      std::snprintf(b, sizeof b, "\\x%02X", static_cast<unsigned char>(ch));
      text += b;
    } else {
      text += ch;
    }
  }
  constexpr std::size_t kLongest = 1000;
  if (text.size() > kLongest) {
    std::size_t cut = kLongest;
    while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;  // not inside a UTF-8 character
    text = text.substr(0, cut) + "... (message cut)";
  }
  std::fprintf(stderr, "mppi-jump: %s: %s\n", kind, text.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"mppi-jump: information-theoretic MPC on jump diffusion processes (reference implementation)"};
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all", "help for every command");
  app.set_version_flag("--version", [] { return version_text(); }, "version, commit, compiler, flags, CPU and kernels");

  SettingFlags run_flags, compare_flags, simulate_flags, sample_flags, update_flags;
  std::string trajectory, results, controls, noise = "on", output, trace, checkpoint, stream = "sampling";
  int checkpoint_every = 25;
  bool as_json = false, progress = false;
  int trials = 1;
  std::string iteration = "0";

  auto* run = app.add_subcommand("run", "one closed-loop episode of Algorithm 1");
  add_controller_flags(run, run_flags);
  run->add_option("--trajectory", trajectory, "write states, controls and the true noise per step (CSV)");
  run->add_flag("--json", as_json, "print the summary as JSON");
  run->add_flag("--progress", progress, "print progress to stderr (default when stderr is a terminal)");
  run->add_option("--checkpoint", checkpoint, "JSON file: saved every --checkpoint-every steps, resumed from if present");
  run->add_option("--checkpoint-every", checkpoint_every, "control steps between checkpoints (default 25)");

  auto* compare = app.add_subcommand("compare", "new (jump-aware) against old (Gaussian-only) on the same disturbances");
  add_controller_flags(compare, compare_flags);
  compare->add_option("--trials", trials, "independent trials (each its own disturbances)");
  compare->add_option("--results", results, "JSON file of finished trials: written after each, resumed from");
  compare->add_flag("--json", as_json, "print the comparison as JSON");
  compare->add_flag("--progress", progress, "print progress to stderr (default when stderr is a terminal)");

  auto* simulate = app.add_subcommand("simulate", "open-loop rollout of a control sequence read from CSV");
  add_model_flags(simulate, simulate_flags);
  simulate->add_option("--controls", controls, "CSV with a header and one column per control, one row per step")->required();
  simulate->add_option("--noise", noise, "on (Gaussian and jumps, true-system streams) | off");
  simulate->add_option("--output", output, "trajectory CSV to write")->required();

  auto* sample = app.add_subcommand("sample", "write the raw noise streams (ε, jump flag, mark) to CSV");
  add_controller_flags(sample, sample_flags);
  sample->add_option("--iteration", iteration, "the key's iteration field (the trial, for --stream true)");
  sample->add_option("--stream", stream, "sampling (the rollouts' streams, default) | true (the true system's, --steps rows)");
  sample->add_option("--output", output, "CSV to write")->required();

  auto* update = app.add_subcommand("update", "one optimisation iteration, with a full trace");
  add_controller_flags(update, update_flags);
  update->add_option("--controls", controls, "nominal controls CSV (horizon rows); default u_init");
  update->add_option("--iteration", iteration, "the key's iteration field (and k of the step size)");
  update->add_option("--trace", trace, "JSON with every sample's noise, costs and weight");
  update->add_option("--output", output, "CSV of the updated controls");

  BenchOptions bench_options;
  auto* bench = app.add_subcommand("bench", "time one iteration: reference against optimized, 1 and all threads");
  bench->add_flag("--json", as_json, "print the measurements as JSON");
  bench->add_option("--repetitions", bench_options.repetitions, "measurements per row; the median is reported (default 3)");
  bench->add_option("--instruction-set", bench_options.instruction_set,
                    "the kernels' instruction set: avx512 | avx2 | sse2 (default: the widest this CPU has)");
  bench->add_flag("--quick", bench_options.quick, "small sizes and short timings (a smoke test, not a measurement)");
  bench->add_flag("--progress", progress, "print each row to stderr as it is measured");

  ReproduceOptions reproduce_options;
  auto* reproduce = app.add_subcommand("reproduce", "Section VI: Tables I-II and Figures 1-6, with a report");
  reproduce->add_option("target", reproduce_options.targets,
                        "table1 | table2 | figures | all | merge (several may be given)")->required();
  reproduce->add_option("--out", reproduce_options.out, "results folder (default reproduction/); rerun to resume");
  reproduce->add_option("--trials", reproduce_options.trials, "trials per row and controller (default: the experiment's, 100)");
  reproduce->add_option("--shard", reproduce_options.shard, "i/n: run the i-th of n deterministic slices of the trials");
  reproduce->add_option("--from", reproduce_options.merge_from, "merge: a shard's --out folder (repeat for each)");
  reproduce->add_option("--experiment", reproduce_options.experiment_file,
                        "run this experiment file instead of the shipped table (see experiments/)");
  reproduce->add_flag("!--no-figures", reproduce_options.draw, "write the figure data but do not draw them");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    print_error("error", std::string(e.what()) + " (see mppi-jump --help)");
    return 2;
  } catch (const InvalidSetting& e) {
    // From a callback during parsing, e.g. --version with a bad MPPI_JUMP_ISA.
    print_error("error", e.what());
    return 2;
  } catch (const std::exception& e) {
    print_error("internal error", e.what());
    return 1;
  }

  try {
    if (*run) return command_run(run_flags, trajectory, as_json, progress, checkpoint, checkpoint_every);
    if (*compare) return command_compare(compare_flags, trials, results, as_json, progress);
    if (*simulate) return command_simulate(simulate_flags, controls, noise, output);
    if (*sample) return command_sample(sample_flags, iteration, stream, output);
    if (*update) return command_update(update_flags, controls, iteration, trace, output);
    if (*reproduce) return run_reproduce(reproduce_options);
    if (*bench) {
      bench_options.progress = progress;
      json report = run_benchmarks(bench_options);
      report["provenance"] = provenance();
      if (as_json)
        std::printf("%s\n", report.dump(2).c_str());
      else
        print_benchmarks(report);
      return 0;
    }
  } catch (const InvalidSetting& e) {
    print_error("error", e.what());
    return 2;
  } catch (const NumericalError& e) {
    print_error("numerical failure", e.what());
    return 1;
  } catch (const std::bad_alloc&) {
    // The memory check refuses what it can foresee; this is what it could not.
    print_error("error", "out of memory (reduce --samples, --horizon, --steps or --iterations)");
    return 2;
  } catch (const std::exception& e) {
    // The last line of defence: nothing escapes main as an abort.
    print_error("internal error", e.what());
    return 1;
  } catch (...) {
    print_error("internal error", "unknown exception");
    return 1;
  }
  return 2;
}
