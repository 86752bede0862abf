#include "mppi_jump/experiment/progress.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace mppi_jump::experiment {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// The time the rest takes at the rate so far (infinite before the first job).
double time_left(long done, long total, double elapsed) {
  if (done <= 0) return INFINITY;
  return (total - done) * (elapsed / static_cast<double>(done));
}

}  // namespace

std::string clock_time(double s) {
  if (!std::isfinite(s) || s < 0) return "--:--:--";
  const long t = std::lround(s);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%02ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  return buf;
}

void Progress::restart(const std::string& name, long jobs) {
  label = name;
  total = jobs;
  done = 0;
  ran = 0;
  start = std::chrono::steady_clock::now();
}

void Progress::start_study(long jobs, int experiments) {
  study_total = jobs;
  study_done = 0;
  study_experiments = experiments;
  study_start = std::chrono::steady_clock::now();
}

void Progress::tick() {
  ++done;
  ++ran;
  ++study_done;
  if (!tty || !enabled) return;
  const double s = seconds_since(start);
  const double rate = ran / std::max(s, 1e-9);
  std::fprintf(stderr, "\r%s: %ld/%ld trials, %.2f/s, %s left   ", label.c_str(), done, total, rate,
               clock_time(time_left(done, total, s)).c_str());
  if (study_experiments > 1)
    std::fprintf(stderr, "(study %ld/%ld, %s left)   ", study_done, study_total,
                 clock_time(time_left(study_done, study_total, seconds_since(study_start))).c_str());
  if (done == total) std::fprintf(stderr, "\n");
}

std::string Progress::counts() const {
  std::string s = std::to_string(done) + "/" + std::to_string(total) + " episodes this run, " +
                  clock_time(time_left(done, total, seconds_since(start))) + " left";
  if (study_experiments > 1)
    s += "; study: " + std::to_string(study_done) + "/" + std::to_string(study_total) + " episodes, " +
         clock_time(time_left(study_done, study_total, seconds_since(study_start))) + " left";
  return s;
}

void Progress::line(const std::string& text) const {
  if (!enabled) return;
  if (tty) std::fprintf(stderr, "\r\033[K");
  std::fprintf(stderr, "%s\n", text.c_str());
}

}  // namespace mppi_jump::experiment
