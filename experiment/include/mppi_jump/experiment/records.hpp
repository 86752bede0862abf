#pragma once
// The records of a results folder: one JSON object a line in calibration.jsonl, trials.jsonl
// (one a trial) and timing.jsonl (its wall time), appended as each trial finishes.
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace mppi_jump::experiment {

/// The key of a trial's record: "t/row/controller/trial" (calibration: "c/candidate/...").
std::string job_key(bool calibration, int row, const std::string& controller, int trial);

/// A number of a record that may be null (NaN written by nlohmann as null).
double number_of(const nlohmann::json& record, const char* key);

/// Whether a trial's record has the fields of this version, of their types and in range, and is
/// the record of its own key (the report indexes rows by the record's fields, finds it by key).
bool record_has_schema(const nlohmann::json& record);
/// The same for a line of timing.jsonl.
bool timing_has_schema(const nlohmann::json& record);
using RecordSchema = bool (*)(const nlohmann::json&);

/// The text of a .jsonl file (`path` only names it in messages): every line that ends in a
/// newline, parsed and checked by `schema`, else InvalidSetting("results", naming the line);
/// `complete_bytes` is where a last line without its newline (an interrupted append) begins.
struct RecordLines {
  std::vector<nlohmann::json> records;
  std::size_t complete_bytes = 0;
};
RecordLines parse_records(const std::string& text, const std::string& path, RecordSchema schema = record_has_schema);

/// The records of the file `p` (none if it does not exist); with `repair`, an interrupted
/// append at its end is cut off (that trial reruns).
std::vector<nlohmann::json> read_records(const std::filesystem::path& p, bool repair,
                                         RecordSchema schema = record_has_schema);

/// Appends one record as a line and syncs it to disk (or InvalidSetting naming "out").
void append_record(const std::filesystem::path& p, const nlohmann::json& record);

/// A file's whole text ("" if it cannot be read).
std::string read_text(const std::filesystem::path& p);

}  // namespace mppi_jump::experiment
