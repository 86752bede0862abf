#pragma once
// One trial: the episode of (experiment, candidate, row, controller, trial index), judged by the
// experiment's success rule with the candidate's tolerances, and its record (a line of
// trials.jsonl without key, phase and row).
#include <cstdint>
#include <memory>

#include <nlohmann/json.hpp>

#include "mppi_jump/experiment/experiment_file.hpp"
#include "mppi_jump/system.hpp"

namespace mppi_jump::experiment {

struct Trial {
  nlohmann::json record;
  EpisodeResult episode;
};

/// The system of a trial with settings `config` under candidate `candidate`: make_system(config)
/// (the settings' parameters, e.g. cart_position_weight) judged by the candidate's task tolerance.
std::unique_ptr<System> trial_system(const Experiment& e, int candidate, const Config& config);

/// Trial `trial` of `controller` on `row` with candidate `candidate` (an index of e.candidates):
/// a pure function of its arguments (its noise is keyed by (seed, trial)), so a rerun is the
/// same trial bit for bit.
Trial run_trial(const Experiment& e, int candidate, const ExperimentRow& row, const ExperimentController& controller,
                int trial, std::uint64_t seed);

}  // namespace mppi_jump::experiment
