#include "mppi_jump/experiment/progress.hpp"

#include <algorithm>
#include <cstdio>

namespace mppi_jump::experiment {

void Progress::restart(const std::string& name, long jobs) {
  label = name;
  total = jobs;
  done = 0;
  ran = 0;
  start = std::chrono::steady_clock::now();
}

void Progress::tick() {
  ++done;
  ++ran;
  if (!tty || !enabled) return;
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double rate = ran / std::max(s, 1e-9);
  const double left = (total - done) / std::max(rate, 1e-12);
  std::fprintf(stderr, "\r%s: %ld/%ld trials, %.2f/s, %02d:%02d:%02d left   ", label.c_str(), done, total, rate,
               static_cast<int>(left / 3600), static_cast<int>(left / 60) % 60, static_cast<int>(left) % 60);
  if (done == total) std::fprintf(stderr, "\n");
}

void Progress::line(const std::string& text) const {
  if (!enabled) return;
  if (tty) std::fprintf(stderr, "\r\033[K");
  std::fprintf(stderr, "%s\n", text.c_str());
}

}  // namespace mppi_jump::experiment
