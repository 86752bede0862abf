#pragma once
// `--shard i/n`: the i-th of n deterministic slices of an experiment's trials.
#include <string>

namespace mppi_jump::experiment {

struct Shard {
  int index = 0, count = 1;
};

/// "i/n" with 0 <= i < n <= 100000 ("" is the whole: 0/1), else InvalidSetting naming "shard".
Shard parse_shard(const std::string& text);

/// Shard i of n owns the (row, trial) pairs whose index t·rows + r is i modulo n: a function of
/// the pair alone (not of the trial count), consecutive pairs in different shards.
bool owned(const Shard& shard, int row, int trial, int rows);

}  // namespace mppi_jump::experiment
