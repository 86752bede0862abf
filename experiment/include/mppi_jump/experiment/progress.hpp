#pragma once
// Progress of a run on stderr: a live line on a terminal, a line per finished trial index in a log.
// A study (several experiments in one `reproduce`) also counts its whole work, so each line says
// how much of the study is done and, at this run's rate, how long the rest takes.
#include <chrono>
#include <string>

namespace mppi_jump::experiment {

struct Progress {
  bool tty = false, enabled = true;
  std::string label;
  long total = 0, done = 0, ran = 0;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  // The study: every episode of every experiment this invocation runs (0: not counted).
  long study_total = 0, study_done = 0;
  int study_experiments = 0;
  std::chrono::steady_clock::time_point study_start = std::chrono::steady_clock::now();
  /// Starts counting `total` jobs of `label`.
  void restart(const std::string& label, long total);
  /// Starts counting the study: `total` episodes over `experiments` experiments.
  void start_study(long total, int experiments);
  /// One job finished (on a terminal: the count, the rate and the time left).
  void tick();
  /// A line of its own (clearing the live line on a terminal).
  void line(const std::string& text) const;
  /// "607/2287 episodes this run, 00:31:10 left" and, in a study of more than one experiment,
  /// "; study: 4120/20160 episodes, 02:10:00 left". Times left are at this run's rate so far.
  std::string counts() const;
};

/// Seconds as hh:mm:ss ("--:--:--" before any rate is known).
std::string clock_time(double seconds);

}  // namespace mppi_jump::experiment
