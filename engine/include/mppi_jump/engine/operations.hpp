#pragma once
// The operations every front end calls (the program's commands, the Python module, reproduce,
// bench): each takes resolved settings and returns a plain struct; front ends parse and render.
#include <cstdint>
#include <functional>
#include <utility>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mppi_jump/engine/settings.hpp"
#include "mppi_jump/mpc.hpp"

namespace mppi_jump::engine {

// --- The implementation registry --------------------------------------------------------------
// reference/, optimized/ and the lockstep rollouts (reference/include/mppi_jump/lockstep.hpp)
// behind one table, as BLIS keeps one context for its reference and
// optimized kernels: the program, the Python module, reproduce, bench and the cross-check tests
// choose by name here. They give the same numbers bit for bit (tests/crosscheck), so the choice
// is not part of the settings that results and checkpoints are keyed by.
struct Implementation {
  const char* name;         // "reference", "optimized", "lockstep"
  const char* description;  // one line, for help texts
  EpisodeResult (*run_episode)(const System&, const MpcSettings&, const ProgressCallback&,
                               const EpisodeCheckpoint*, const CheckpointCallback&);
  IterationResult (*optimize_control_sequence)(const System&, const reference::Sampler&, UpdateLaw, double,
                                               const Vector&, const ControlSequence&, std::uint64_t);
  std::vector<SampleRollout> (*sample_rollouts)(const System&, const reference::Sampler&, const Vector&,
                                                const ControlSequence&, std::uint64_t);
  // optimize_control_sequence with a workspace kept across calls (optimized/'s Optimizer, as its
  // run_episode keeps one) and without the per-sample records: for a caller that iterates one
  // system and sampler many times (engine::Controller, bench). The same numbers.
  reference::IterationFunction (*iteration_with_workspace)(const System&, const reference::Sampler&);
};
// Every registered implementation, the reference first.
const std::vector<Implementation>& implementations();
// The one called `name`, or InvalidSetting("implementation", "must be reference, optimized or lockstep ...").
const Implementation& find_implementation(const std::string& name);

// --- What an episode achieved ------------------------------------------------------------------
// The numbers every front end reports of an episode (run --json, compare, reproduce's records,
// the Python module's run), computed once.
struct EpisodeSummary {
  int true_jumps = 0;              // jumps of the true system over the executed steps
  long long steps_executed = 0;
  std::vector<double> final_state;
  double median_effective_sample_size = 0;  // NaN when no iteration ran
  double p10_effective_sample_size = 0, p90_effective_sample_size = 0;  // likewise
};
EpisodeSummary summarize_episode(const EpisodeResult& episode);

// --- One iteration (mppi-jump update, mppi_jump.update) -----------------------------------------
// Algorithm 1's loop body once, from the configured initial state and `controls` (u_init
// repeated when null), with iteration key `iteration` (also k of the step size).
struct UpdateOutcome {
  Vector initial_state;
  ControlSequence controls_before;
  IterationResult result;  // with every sample's record
};
// `settings` are make_mpc_settings(config, system) (the caller has them: it validated with them).
UpdateOutcome one_update(const Config& config, const MpcSettings& settings, const System& system,
                         const Implementation& implementation, const ControlSequence* controls,
                         std::uint64_t iteration);

// Eq. (5)'s free energy of the iteration's start, by importance sampling from S̃ (either law:
// F is a property of the state, not of the update), with E3's c^{p/2}. Computed on demand: it
// throws NumericalError where no S̃ is finite, which the sg law's update itself survives.
double free_energy_estimate(const Config& config, const System& system, const IterationResult& result);

// --- New against old on the same disturbances (mppi-jump compare, mppi_jump.compare) --------------
// Trials 0..trials−1, each run with controller new then old (trial t: its own disturbances,
// the same for both), skipping those already in `finished` (records of episode_record with
// "trial", as compare --results holds them). After each new record, `saved` gets every
// record so far; `progress` gives each episode's progress callback.
struct CompareOutcome {
  nlohmann::json records;  // every (trial, controller) record, finished ones included
  std::vector<EpisodeResult> episodes;  // the episodes run now (when keep_episodes), in run order
  int trials = 0;
  int success_new = 0, success_old = 0, only_new = 0, only_old = 0;
  double mean_cost_new = 0, mean_cost_old = 0;
  std::pair<double, double> wilson_new, wilson_old;  // 95 %
  double mcnemar_p = 1;
  bool aborted_any = false;
};
// The trials compare takes: 1..1000000, or InvalidSetting naming "trials".
void require_compare_trials(int trials);
CompareOutcome compare_controllers(
    const Config& base, const System& system, const Implementation& implementation, int trials,
    nlohmann::json finished = nlohmann::json::array(),
    const std::function<void(const nlohmann::json& records)>& saved = {},
    const std::function<ProgressCallback(int trial, const std::string& controller)>& progress = {},
    bool keep_episodes = false);

// --- The noise streams (mppi-jump sample, mppi_jump.sample) ------------------------------------
// Every draw of `stream` (settings.hpp's noise_stream) keyed (iteration, sample, step), in sample
// then step order, as the rollouts or the true system draw them.
void for_each_draw(const NoiseStream& stream, std::uint64_t iteration,
                   const std::function<void(int sample, int step, const StepNoise& noise)>& visit);

// --- Open-loop simulation (mppi-jump simulate) --------------------------------------------------
// The true system driven by `controls` (m x T) from the configured initial state, with the
// true system's noise of trial 0 (or none when `noise` is false), stepped as Algorithm 1 steps
// it (reference::true_system_step). The episode's running cost, outcome and ESS are not filled.
EpisodeResult simulate_open_loop(const Config& config, const System& system, const ControlSequence& controls,
                                 bool noise);

}  // namespace mppi_jump::engine
