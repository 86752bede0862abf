// A results folder read back (`reproduce` resuming, `reproduce merge`): the input as the lines
// of trials.jsonl / calibration.jsonl and of timing.jsonl (records.cpp parse_records with each
// schema), then what a resume and a merge do with the records (by key, the trial count), and
// the input as a shard's manifest.json (parse_manifest, parse_shard, the experiment parsed as
// merge parses it).
#include <map>

#include "fuzz_common.hpp"
#include "mppi_jump/experiment/experiment_file.hpp"
#include "mppi_jump/experiment/records.hpp"
#include "mppi_jump/experiment/results_folder.hpp"
#include "mppi_jump/experiment/shard.hpp"

using namespace mppi_jump;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  fuzz::limit_memory();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  fuzz::expecting_invalid_setting([&] {
    const auto lines = experiment::parse_records(text, "fuzz.jsonl");
    std::map<std::string, nlohmann::json> done;
    for (const auto& r : lines.records) done[r.at("key").get<std::string>()] = r;
    (void)experiment::recorded_trials(done);
    // What the report reads of every record (trials.csv, the cells, the calibration).
    for (const auto& [key, r] : done) {
      (void)(r["controller"].get<std::string>() + r["outcome"].get<std::string>() + r["task"].get<std::string>());
      (void)r["row"].get<int>();
      (void)(r["trial"].get<int>() + 1);  // the trial count of a resume or a merge
      (void)(r["success"].get<bool>() + r["task_success"].get<bool>() + r["aborted"].get<bool>());
      (void)(experiment::number_of(r, "running_cost") + experiment::number_of(r, "ess_median") /
             r["samples"].get<double>() + r["true_jumps"].get<double>());
      (void)r["nonfinite_samples"].get<long long>();
      (void)(r["running_cost"].dump() + r["true_jumps"].dump() + r["ess_median"].dump() + r["samples"].dump());
    }
  });
  fuzz::expecting_invalid_setting([&] {
    for (const auto& r : experiment::parse_records(text, "timing.jsonl", experiment::timing_has_schema).records)
      (void)(r.at("seconds").get<double>() + r.at("threads").get<int>());
  });
  fuzz::expecting_invalid_setting([&] {
    const experiment::Manifest m = experiment::parse_manifest(text, "manifest.json");
    (void)experiment::parse_shard(m.shard);
    (void)experiment::experiment_with_trials(m.experiment, 1);
  });
  return 0;
}
