#pragma once
// Output files are written whole or not at all: to a temporary beside the target, then renamed.
#include <cstdint>
#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mppi_jump/mpc.hpp"

namespace mppi_jump::engine {

// Writes `path` atomically: `write` fills a stream; on any error nothing is left behind.
void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write);

// Refuses, before any work, an output path that cannot be written: a directory, a missing or
// read-only folder. A probe file beside the target is created and removed; the target itself is
// not touched (it is written atomically at the end).
void require_writable_output(const std::string& field, const std::string& path);

// As require_writable_output, for an output that must be given (an empty path is refused).
void require_output_named(const std::string& field, const std::string& path);

// Settings files (--config, --experiment) are a few kB; one above this is refused before it is
// read (a 50 MB or 10 GB file would be parsed for seconds, or exhaust the memory).
inline constexpr std::uintmax_t kSettingsFileLimit = 16u << 20;  // 16 MiB
// Refuses a regular file larger than `bytes`, naming `field`, the size and the limit.
void require_size_at_most(const std::string& field, const std::string& path, std::uintmax_t bytes, const char* what);

// Reads a CSV of numbers with a header line; every row must have the same number of columns.
Matrix read_numeric_csv(const std::string& path, std::vector<std::string>* header = nullptr);
// The same from a stream (`path` only names it in messages): what the file version parses with,
// and what fuzz/fuzz_csv.cpp feeds. Throws InvalidSetting("controls file", ...).
Matrix read_numeric_csv(std::istream& in, const std::string& path, std::vector<std::string>* header = nullptr);
// The one CSV reader, for any file: errors name `field`; with `finite_only` false, "nan" and
// "inf" are read as numbers (a CSV the program wrote itself, such as a kept trajectory, holds
// the states of a diverged episode).
Matrix read_numeric_csv(std::istream& in, const std::string& path, std::vector<std::string>* header,
                        const std::string& field, bool finite_only);

// Refuses, before any work, a folder that cannot be made or written in (for `field`): it is
// created if missing, and a probe file is written in it and removed.
void require_writable_folder(const std::string& field, const std::string& folder);

// A JSON file given for `field` (config, checkpoint, results), or InvalidSetting naming it.
nlohmann::json read_json_file(const std::string& path, const std::string& field = "config");
// The parsing part of read_json_file (fuzz/ feeds it directly).
nlohmann::json parse_json(std::istream& in, const std::string& path, const std::string& field);

// `compare --results`: the record written after every finished trial (non-finite numbers as
// text), and, reading one back, the finished trials of a file made with `settings`: its format,
// its settings and every record checked for what compare reads (else InvalidSetting naming
// "results").
nlohmann::json results_to_json(nlohmann::json record);
nlohmann::json compare_trials_from_json(const nlohmann::json& previous, const nlohmann::json& settings,
                                        const std::string& path);
// The record of (trial, controller) among `trials`, or nullptr.
const nlohmann::json* find_compare_trial(const nlohmann::json& trials, int trial, const std::string& controller);
// compare's paired counts over trials 0..count−1 (each present for both controllers, else
// InvalidSetting), the mean costs summed in trial order.
struct PairedSummary {
  int success_new = 0, success_old = 0, only_new = 0, only_old = 0;
  double mean_cost_new = 0, mean_cost_old = 0;
};
PairedSummary paired_summary(const nlohmann::json& trials, int count);

// Refuses a path that is a directory (reading one throws from inside libstdc++), naming `field`.
void require_readable_file(const std::string& field, const std::string& path);

// The "format" of the files the program reads back; a file without it, or with another, is
// refused naming the file and the expected value.
inline constexpr const char* kCheckpointFormat = "mppi-jump checkpoint 1";       // run --checkpoint
inline constexpr const char* kCompareResultsFormat = "mppi-jump compare results 1";  // compare --results
void require_format(const std::string& field, const std::string& path, const nlohmann::json& json,
                    const char* expected);
// "samples is 4 in the file, 5 now; ..." (at most three differences).
std::string settings_difference(const nlohmann::json& stored, const nlohmann::json& now);

// A double in a file the program reads back: a number, or "inf", "-inf", "nan" (JSON has no
// non-finite numbers; nlohmann would write null and could not read it back).
nlohmann::json finite_or_text(double value);
std::optional<double> number_or_text(const nlohmann::json& value);

// A checkpoint of `run --checkpoint`: its format, the settings it belongs to and the episode so
// far (only the filled columns; doubles round-trip exactly through JSON).
nlohmann::json checkpoint_to_json(const EpisodeCheckpoint& checkpoint, const nlohmann::json& settings);
// The checkpoint for `settings`; throws InvalidSetting naming "checkpoint" and the file `path`
// if it is of another format, other settings, or does not fit.
EpisodeCheckpoint checkpoint_from_json(const nlohmann::json& json, const nlohmann::json& settings,
                                       const System& system, int steps, int horizon, int iterations,
                                       const std::string& path);

// t, states, controls, true noise per step (the trajectory of `run`).
void write_episode_csv(std::ostream& out, const System& system, const EpisodeResult& episode,
                       double dt);

}  // namespace mppi_jump::engine
