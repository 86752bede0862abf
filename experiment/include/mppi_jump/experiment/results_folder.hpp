#pragma once
// A results folder (--out DIR/<experiment>): manifest.json (what ran there), calibration.jsonl
// and trials.jsonl (the records), timing.jsonl, trajectories/ (the states of the figures' rows),
// then the report's files and provenance.json.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mppi_jump/experiment/experiment_file.hpp"
#include "mppi_jump/experiment/shard.hpp"
#include "mppi_jump/system.hpp"

namespace mppi_jump::experiment {

/// The folder's identity: the experiment without its trial count (trial t's result does not
/// depend on how many trials there are, so a folder grows from 25 to 100 trials without
/// rerunning the first 25), and the shard.
nlohmann::json manifest_of(const Experiment& e, const Shard& shard);

/// True when `manifest` is `previous` with controllers appended to the experiment's list, and at
/// most the title, the notes or a kept controller's baseline changed: nothing a record depends on.
/// Such a run grows the folder (claim_folder accepts it and rewrites the manifest).
bool extends_run(const nlohmann::json& previous, const nlohmann::json& manifest);

/// Creates the folder and its manifest, or checks that the folder was started with the same
/// arguments or ones that extend the run (else InvalidSetting naming "out").
void claim_folder(const std::filesystem::path& dir, const nlohmann::json& manifest);

/// The records of the complete calibration of `e` in `source` (another folder of the same
/// experiment, e.g. one run with --calibration-only) that `dir` lacks: appended to `dir`'s
/// calibration.jsonl, a shard does not rerun the calibration. Checks only, writes nothing (so a
/// refusal leaves no folder behind): InvalidSetting naming "calibration-from" if `source` ran
/// another experiment, holds an incomplete calibration, or disagrees with a record `dir` holds.
std::vector<nlohmann::json> calibration_to_import(const Experiment& e, const std::filesystem::path& dir,
                                                  const std::filesystem::path& source);

/// A shard folder's manifest.json as merge reads it (`path` names it in messages), or
/// InvalidSetting naming "from": the experiment and the shard's "i/n" ("" for none).
struct Manifest {
  nlohmann::json experiment;
  std::string shard;
};
Manifest parse_manifest(const std::string& text, const std::string& path);

/// The records a folder holds, by key.
struct Folder {
  std::filesystem::path dir;
  std::map<std::string, nlohmann::json> done;
};
/// With `repair`, interrupted appends at the ends of the .jsonl files are cut off.
Folder load_folder(const std::filesystem::path& dir, bool repair);

/// The jobs of a phase: rows (calibration: its units, candidates x calibration rows) x trials x
/// controllers.
struct Phase {
  int rows, trials;
  std::vector<std::string> names;
};
Phase phase_of(const Experiment& e, bool calibration);

/// Records in canonical order (trial, row, controller as listed): the order one uninterrupted
/// process appends them in; a merge or a resume writes the same bytes.
std::vector<const nlohmann::json*> canonical(const Experiment& e, const std::map<std::string, nlohmann::json>& done,
                                             bool calibration);
/// Rewrites calibration.jsonl and trials.jsonl with every record held, in canonical order over
/// all trial indices present.
void rewrite_canonically(const Experiment& e, const Folder& folder);
/// Whether `done` holds every job of the experiment.
bool complete(const Experiment& e, const std::map<std::string, nlohmann::json>& done);
/// One more than the largest trial index of the table's records (0 for none).
int recorded_trials(const std::map<std::string, nlohmann::json>& done);

/// trajectories/r<row>-<controller>-t<trial>.csv, relative to the folder.
std::string trajectory_name(int row, const std::string& controller, int trial);
/// t and every `stride`-th state of an episode (the figures' data).
void write_trajectory(const std::filesystem::path& p, const System& system, const Matrix& states, double dt, int stride);
/// A kept trajectory (rows t, states...): numbers, "nan"/"inf" allowed (an aborted episode's last
/// state); `header` gets the column names. InvalidSetting naming "results" if missing or corrupted.
Matrix read_trajectory(const std::filesystem::path& p, std::vector<std::string>& header);

/// provenance.json: this machine, and the threads, commits and wall time of the trials run in
/// `sources` (their timing.jsonl).
void write_provenance(const std::filesystem::path& dir, const std::vector<std::filesystem::path>& sources);

}  // namespace mppi_jump::experiment
