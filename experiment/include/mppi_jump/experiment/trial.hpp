#pragma once
// One trial: the episode of (experiment, candidate, row, controller, trial index), judged by the
// experiment's success rule, and its record (a line of trials.jsonl without key, phase and row).
#include <cstdint>

#include <nlohmann/json.hpp>

#include "mppi_jump/experiment/experiment_file.hpp"
#include "mppi_jump/system.hpp"

namespace mppi_jump::experiment {

struct Trial {
  nlohmann::json record;
  EpisodeResult episode;
};

/// Trial `trial` of `controller` on `row` with `candidate`: a pure function of its arguments
/// (its noise is keyed by (seed, trial)), so a rerun is the same trial bit for bit.
Trial run_trial(const Experiment& e, const System& system, const nlohmann::json& candidate, const ExperimentRow& row,
                const ExperimentController& controller, int trial, std::uint64_t seed);

}  // namespace mppi_jump::experiment
