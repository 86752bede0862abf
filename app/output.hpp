#pragma once
// Output files are written whole or not at all: to a temporary beside the target, then renamed.
#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "mppi_jump/mpc.hpp"

namespace mppi_jump::app {

// Writes `path` atomically: `write` fills a stream; on any error nothing is left behind.
void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write);

// Reads a CSV of numbers with a header line; every row must have the same number of columns.
Matrix read_numeric_csv(const std::string& path, std::vector<std::string>* header = nullptr);

// t, states, controls, true noise per step (the trajectory of `run`).
void write_episode_csv(std::ostream& out, const System& system, const EpisodeResult& episode,
                       double dt);

}  // namespace mppi_jump::app
