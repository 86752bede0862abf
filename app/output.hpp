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
