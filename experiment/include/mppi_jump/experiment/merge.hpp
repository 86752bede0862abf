#pragma once
// `reproduce merge`: the shards of each experiment, run apart (--shard i/n), joined into one
// folder byte for byte what one process would have written, then reported.
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "mppi_jump/experiment/progress.hpp"

namespace mppi_jump::experiment {

/// Merges every experiment folder (with a manifest.json) found in the `from` folders into
/// out/<experiment>; `trials` > 0 reports that many trials (else as many as recorded). Refuses,
/// naming "from", shards of other experiments or splits, missing or repeated shards, records
/// that disagree, and trials missing. Returns the experiments merged.
std::set<std::string> merge_shards(const std::vector<std::string>& from, const std::filesystem::path& out, int trials,
                                   Progress& progress);

}  // namespace mppi_jump::experiment
