#pragma once
// Progress of a run on stderr: a live line on a terminal, a line per finished trial index in a log.
#include <chrono>
#include <string>

namespace mppi_jump::experiment {

struct Progress {
  bool tty = false, enabled = true;
  std::string label;
  long total = 0, done = 0, ran = 0;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  /// Starts counting `total` jobs of `label`.
  void restart(const std::string& label, long total);
  /// One job finished (on a terminal: the count, the rate and the time left).
  void tick();
  /// A line of its own (clearing the live line on a terminal).
  void line(const std::string& text) const;
};

}  // namespace mppi_jump::experiment
