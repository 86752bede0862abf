#pragma once
// The JSON records the program writes of an episode and of one iteration (the formats that
// compare --results and update --trace files hold; files.hpp reads them back).
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "mppi_jump/engine/operations.hpp"

namespace mppi_jump::engine {

// The summary of one episode in `run --json` and in every record of `compare --results`
// (the fields compare_trials_from_json checks when it reads them back).
nlohmann::json episode_record(const System& system, const std::string& controller, const std::string& law,
                              const EpisodeResult& episode);

// The JSON of `update --trace`: the settings, the iteration's inputs and result, and every
// sample (noise, marks, jumps, perturbation, costs and weight). The caller adds "provenance".
nlohmann::json update_trace(const Config& config, const System& system, std::uint64_t iteration,
                            const UpdateOutcome& update);

// A matrix as the list of its rows.
nlohmann::json matrix_json(const Matrix& m);

}  // namespace mppi_jump::engine
