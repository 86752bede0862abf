#pragma once
// Output files are written whole or not at all: to a temporary beside the target, then renamed.
#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mppi_jump/mpc.hpp"

namespace mppi_jump::app {

// Writes `path` atomically: `write` fills a stream; on any error nothing is left behind.
void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write);

// Refuses, before any work, an output path that cannot be written: a directory, a missing or
// read-only folder. A probe file beside the target is created and removed; the target itself is
// not touched (it is written atomically at the end).
void require_writable_output(const std::string& field, const std::string& path);

// Reads a CSV of numbers with a header line; every row must have the same number of columns.
Matrix read_numeric_csv(const std::string& path, std::vector<std::string>* header = nullptr);
// The same from a stream (`path` only names it in messages): what the file version parses with,
// and what fuzz/fuzz_csv.cpp feeds. Throws InvalidSetting("controls file", ...).
Matrix read_numeric_csv(std::istream& in, const std::string& path, std::vector<std::string>* header = nullptr);

// A JSON file given for `field` (config, checkpoint, results), or InvalidSetting naming it.
nlohmann::json read_json_file(const std::string& path, const std::string& field);
// The parsing part of read_json_file (fuzz/ feeds it directly).
nlohmann::json parse_json(std::istream& in, const std::string& path, const std::string& field);

// `compare --results`: the finished trials of a results file made with `settings`; every record
// has what compare reads back (trial, controller new|old, success, running_cost, outcome), else
// InvalidSetting naming "results".
nlohmann::json compare_trials_from_json(const nlohmann::json& previous, const nlohmann::json& settings,
                                        const std::string& path);
// The record of (trial, controller) among `trials`, or nullptr.
const nlohmann::json* find_compare_trial(const nlohmann::json& trials, int trial, const std::string& controller);
// compare's paired counts over trials 0..count−1 (each must be present for both controllers).
struct PairedSummary {
  int success_new = 0, success_old = 0, only_new = 0, only_old = 0;
  double mean_cost_new = 0, mean_cost_old = 0;
};
PairedSummary paired_summary(const nlohmann::json& trials, int count);

// Refuses a path that is a directory (reading one throws from inside libstdc++), naming `field`.
void require_readable_file(const std::string& field, const std::string& path);

// A checkpoint of `run --checkpoint`: the settings it belongs to and the episode so far
// (only the filled columns; doubles round-trip exactly through JSON).
nlohmann::json checkpoint_to_json(const EpisodeCheckpoint& checkpoint, const nlohmann::json& settings);
// The checkpoint for `settings`; throws InvalidSetting naming "checkpoint" if it does not fit.
EpisodeCheckpoint checkpoint_from_json(const nlohmann::json& json, const nlohmann::json& settings,
                                       const System& system, int steps, int horizon);

// t, states, controls, true noise per step (the trajectory of `run`).
void write_episode_csv(std::ostream& out, const System& system, const EpisodeResult& episode,
                       double dt);

}  // namespace mppi_jump::app
