#include "mppi_jump/experiment/records.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "mppi_jump/validation.hpp"

namespace mppi_jump::experiment {

namespace fs = std::filesystem;
using nlohmann::json;

std::string job_key(bool calibration, int row, const std::string& controller, int trial) {
  return std::string(calibration ? "c" : "t") + "/" + std::to_string(row) + "/" + controller + "/" + std::to_string(trial);
}

double number_of(const json& r, const char* key) {
  const json& v = r.at(key);
  return v.is_null() ? std::nan("") : v.get<double>();
}

namespace {

// An integer in lo..hi, of either of nlohmann's integer types (a negative one is never unsigned).
bool integer_in(const json& v, long long lo, long long hi) {
  if (v.is_number_unsigned()) return v.get<std::uint64_t>() <= static_cast<std::uint64_t>(hi);
  return v.is_number_integer() && v.get<long long>() >= lo && v.get<long long>() <= hi;
}

constexpr long long kMaxRow = 2147483647;  // rows and candidates: ints
constexpr long long kMaxTrial = 999999;    // experiment.trials <= 1000000 (so trial + 1 is an int)
// A count of an episode (samples, jumps, non-finite samples): a sum over a million trials
// (2^20) stays within a long long.
constexpr long long kMaxCount = 1LL << 42;

}  // namespace

bool record_has_schema(const json& r) {
  if (!r.is_object()) return false;
  for (const char* k : {"key", "phase", "controller", "outcome", "task"})
    if (!r.contains(k) || !r[k].is_string()) return false;
  if (!r.contains("row") || !integer_in(r["row"], 0, kMaxRow)) return false;
  if (!r.contains("trial") || !integer_in(r["trial"], 0, kMaxTrial)) return false;
  for (const char* k : {"samples", "true_jumps", "nonfinite_samples", "steps_executed"})
    if (!r.contains(k) || !integer_in(r[k], 0, kMaxCount)) return false;
  for (const char* k : {"success", "task_success", "aborted"})
    if (!r.contains(k) || !r[k].is_boolean()) return false;
  for (const char* k : {"running_cost", "ess_min", "ess_p10", "ess_median", "ess_p90"})
    if (!r.contains(k) || !(r[k].is_number() || r[k].is_null())) return false;
  if (!r.contains("final_state") || !r["final_state"].is_array()) return false;
  const std::string& phase = r["phase"].get_ref<const std::string&>();
  return (phase == "calibration" || phase == "table") &&
         r["key"] == job_key(phase == "calibration", r["row"].get<int>(), r["controller"].get<std::string>(),
                             r["trial"].get<int>());
}

bool timing_has_schema(const json& r) {
  return r.is_object() && r.contains("key") && r["key"].is_string() && r.contains("seconds") &&
         r["seconds"].is_number() && r.contains("threads") && r["threads"].is_number_integer();
}

RecordLines parse_records(const std::string& text, const std::string& path, RecordSchema schema) {
  RecordLines out;
  std::size_t start = 0, line = 1;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    if (end == std::string::npos) break;
    try {
      out.records.push_back(json::parse(text.substr(start, end - start)));
      if (!schema(out.records.back())) throw std::runtime_error("schema");
    } catch (const std::exception&) {
      throw InvalidSetting("results", "'" + path + "' line " + std::to_string(line) +
                                          " is corrupted or from another version; delete the folder or that line to go on");
    }
    start = end + 1;
    ++line;
  }
  out.complete_bytes = start;
  return out;
}

std::vector<json> read_records(const fs::path& p, bool repair, RecordSchema schema) {
  if (!fs::exists(p)) return {};
  if (fs::is_directory(p)) throw InvalidSetting("results", "'" + p.string() + "' is a directory");
  const std::string text = read_text(p);
  RecordLines lines = parse_records(text, p.string(), schema);
  if (repair && lines.complete_bytes < text.size()) fs::resize_file(p, lines.complete_bytes);
  return std::move(lines.records);
}

void append_record(const fs::path& p, const json& record) {
  const std::string line = record.dump() + "\n";
  const int fd = ::open(p.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  if (fd < 0) throw InvalidSetting("out", "cannot append to '" + p.string() + "'");
  const ssize_t written = ::write(fd, line.data(), line.size());
  const bool ok = written == static_cast<ssize_t>(line.size()) && ::fsync(fd) == 0;
  ::close(fd);
  if (!ok) throw InvalidSetting("out", "cannot append to '" + p.string() + "' (disk full?)");
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace mppi_jump::experiment
