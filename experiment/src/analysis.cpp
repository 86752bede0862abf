#include "mppi_jump/experiment/analysis.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "mppi_jump/engine/settings.hpp"
#include "mppi_jump/engine/statistics.hpp"
#include "mppi_jump/mpc.hpp"
#include "mppi_jump/noise.hpp"
#include "mppi_jump/validation.hpp"
#include "mppi_jump/experiment/records.hpp"
#include "mppi_jump/experiment/results_folder.hpp"
#include "mppi_jump/experiment/success_rules.hpp"
#include "mppi_jump/experiment/trial.hpp"

namespace mppi_jump::experiment {

using namespace mppi_jump::engine;

namespace fs = std::filesystem;
using nlohmann::json;
using Records = std::map<std::string, json>;

std::string formatted(const char* format, double a) {
  char b[64];
  std::snprintf(b, sizeof b, format, a);
  return b;
}

namespace {

const auto fmt = formatted;

Cell cell_of(const Experiment& e, const Records& done, int r, const std::string& name) {
  Cell c;
  std::vector<double> ess;
  for (int t = 0; t < e.trials; ++t) {
    const json& rec = done.at(job_key(false, r, name, t));
    c.successes += rec.at("success").get<bool>();
    c.task_successes += rec.at("task_success").get<bool>();
    c.mean_cost += number_of(rec, "running_cost") / e.trials;
    c.mean_jumps += rec.at("true_jumps").get<double>() / e.trials;
    c.nonfinite += rec.at("nonfinite_samples").get<long long>();
    c.aborted += rec.at("aborted").get<bool>();
    ess.push_back(100.0 * number_of(rec, "ess_median") / rec.at("samples").get<double>());
  }
  c.trials = e.trials;
  c.ess_p10 = quantile(ess, 0.1);
  c.ess_median = median(ess);
  c.ess_p90 = quantile(ess, 0.9);
  return c;
}

// The paired trials of `name` and `other` on row r: the same world noise in every trial.
Pairing pair_with(const Experiment& e, const Records& done, int r, const std::string& name, const std::string& other) {
  Pairing p;
  for (int t = 0; t < e.trials; ++t) {
    const bool a = done.at(job_key(false, r, name, t))["success"].get<bool>();
    const bool b = done.at(job_key(false, r, other, t))["success"].get<bool>();
    p.only_first += a && !b;
    p.only_old += b && !a;
  }
  p.p = mcnemar_p_value(p.only_first, p.only_old);
  return p;
}

double setting_number(const Experiment& e, const ExperimentRow& row, const std::string& key) {
  const Config c = trial_config(e, e.candidates[0], row, e.controllers[0], e.seed);
  const json j = to_json(c);
  const json& v = j.at(key);
  // A covariance given as a list (diagonal) or a matrix is compared by its first entry.
  if (v.is_number()) return v.get<double>();
  return v.at(0).is_number() ? v.at(0).get<double>() : v.at(0).at(0).get<double>();
}

double setting_of(const RowAnalysis& row, const std::string& key) {
  return key == "samples" ? row.samples : key == "sigma_j" ? row.sigma_j : row.nu;
}

// Roll angle of the quadrotor's quaternion (w, x, y, z) at states 6..9.
double roll_of(const Vector& s) {
  return std::atan2(2.0 * (s[6] * s[7] + s[8] * s[9]), 1.0 - 2.0 * (s[7] * s[7] + s[8] * s[8]));
}

// The mean, sd and total variance over `runs` (time x (1 + states) each), into b.
double moments(const std::vector<Matrix>& runs, Eigen::Index n, bool roll, Bands* b) {
  const Eigen::Index k = n + (roll ? 1 : 0);
  const Eigen::Index T = runs.empty() ? 0 : runs[0].rows();
  if (b) b->mean = Matrix::Zero(k, T), b->sd = Matrix::Zero(k, T);
  const double K = static_cast<double>(runs.size());
  double total = 0;
  for (Eigen::Index t = 0; t < T; ++t) {
    for (Eigen::Index i = 0; i < k; ++i) {
      std::vector<double> v;
      for (const Matrix& m : runs) {
        const Vector s = m.row(t).segment(1, n).transpose();
        v.push_back(i < n ? s[i] : roll_of(s));
      }
      double mean = 0, ss = 0;  // two passes: the sample variance without cancellation
      for (double x : v) mean += x / K;
      for (double x : v) ss += (x - mean) * (x - mean);
      const double var = K > 1 ? ss / (K - 1) : 0.0;
      if (b) b->mean(i, t) = mean, b->sd(i, t) = std::sqrt(var);
      if (i < n) total += var;  // the states only, not the derived roll
    }
  }
  return total;
}

}  // namespace

bool freezes_crashes(const Experiment& e) { return e.system == "quadrotor"; }

namespace {

Bands bands_of(const Experiment& e, const fs::path& dir, int r, const std::string& controller) {
  Bands b;
  std::vector<Matrix> runs;
  Eigen::Index longest = 0;
  std::vector<Matrix> all;
  for (int t = 0; t < e.trials; ++t) {
    std::vector<std::string> header;
    all.push_back(read_trajectory(dir / trajectory_name(r, controller, t), header));
    if (b.names.empty()) b.names.assign(header.begin() + 1, header.end());
    longest = std::max(longest, all.back().rows());
  }
  for (const Matrix& m : all) {
    if (m.rows() == longest && m.allFinite())
      runs.push_back(m);
    else
      ++b.excluded;
  }
  b.used = static_cast<int>(runs.size());
  const bool quadrotor = e.system == "quadrotor";
  const Eigen::Index n = static_cast<Eigen::Index>(b.names.size());
  b.total_variance_with_post_crash = moments(runs, n, quadrotor, nullptr);
  // A crash (quadrotor_crash_outcome: z < 0) freezes the run at the first kept time below the floor.
  if (freezes_crashes(e)) {
    if (n <= quadrotor_height || b.names[quadrotor_height] != "pz")
      throw InvalidSetting("results", "the trajectories' states do not hold the quadrotor's height pz where the crash rule reads it");
    const Eigen::Index col = 1 + quadrotor_height;  // column 0 is t
    for (Matrix& m : runs)
      for (Eigen::Index t = 0; t < m.rows(); ++t)
        if (m(t, col) < 0) {
          ++b.frozen;
          for (Eigen::Index later = t + 1; later < m.rows(); ++later) m.row(later).tail(n) = m.row(t).tail(n);
          break;
        }
  }
  if (quadrotor) b.names.push_back("roll");
  for (Eigen::Index t = 0; t < (runs.empty() ? 0 : longest); ++t) b.time.push_back(runs[0](t, 0));
  b.total_variance = moments(runs, n, quadrotor, &b);
  return b;
}

// The paper's findings on the success counts (Tables I-II).
void check_findings(const Experiment& e, Analysis& a) {
  auto verdict = [&](const std::string& finding, bool confirmed, const std::string& evidence) {
    a.findings.push_back({finding, confirmed, evidence});
  };
  const auto& rows = a.rows;
  {
    int ge = 0, better = 0, worse = 0;
    for (const RowAnalysis& row : rows) {
      ge += row.cells.at("new").successes >= row.cells.at("old").successes;
      const Pairing& p = row.vs_old.at("new");
      better += p.p < 0.05 && p.only_first > p.only_old;
      worse += p.p < 0.05 && p.only_old > p.only_first;
    }
    verdict("New MPPI succeeds at least as often as old in every row", ge == static_cast<int>(e.rows.size()),
            "new >= old in " + std::to_string(ge) + " of " + std::to_string(e.rows.size()) +
                " rows; McNemar p < 0.05 in favour of new in " + std::to_string(better) + ", of old in " +
                std::to_string(worse) + ".");
  }
  auto paper_of = [&](std::size_t r, const std::string& name) {
    const json& p = e.rows[r].paper;
    return p.is_object() && p.contains(name) && p[name].is_number() ? p[name].get<double>() : -1.0;
  };
  // A controller the paper reports at 100 % in every row: that is its finding.
  for (const std::string name : {"new", "old"}) {
    bool perfect = true;
    int rows_perfect = 0;
    for (std::size_t r = 0; r < e.rows.size(); ++r) {
      perfect &= paper_of(r, name) == 100.0;
      rows_perfect += rows[r].cells.at(name).successes == rows[r].cells.at(name).trials;
    }
    if (perfect)
      verdict(name + " MPPI succeeds in every trial of every row (the paper: 100 % throughout)",
              rows_perfect == static_cast<int>(e.rows.size()),
              "every trial succeeded in " + std::to_string(rows_perfect) + " of " + std::to_string(e.rows.size()) + " rows.");
  }
  // Monotone trends: group the rows by every setting but the one that varies.
  auto trend = [&](const std::string& key, const std::string& other, const std::string& text) {
    // Whether the paper's rows of a group show fewer successes at larger values of `key`.
    auto paper_shows_trend = [&](const std::string& name) {
      std::map<std::pair<double, double>, std::vector<std::pair<double, double>>> g;
      for (std::size_t r = 0; r < e.rows.size(); ++r)
        g[{setting_of(rows[r], other), rows[r].samples}].push_back({setting_of(rows[r], key), paper_of(r, name)});
      bool shows = false;
      for (auto& [k, m] : g) {
        if (m.size() < 2) continue;
        std::sort(m.begin(), m.end());
        shows |= m.back().second >= 0 && m.back().second < m.front().second;
      }
      return shows;
    };
    std::map<std::pair<double, double>, std::vector<std::pair<double, int>>> groups;
    for (std::size_t r = 0; r < e.rows.size(); ++r)
      groups[{setting_of(rows[r], other), rows[r].samples}].push_back({setting_of(rows[r], key), static_cast<int>(r)});
    for (const std::string name : {"old", "new"}) {
      bool any = false, monotone = true;
      std::string evidence;
      for (auto& [g, members] : groups) {
        if (members.size() < 2) continue;
        any = true;
        std::sort(members.begin(), members.end());
        evidence += "at " + other + " " + fmt("%g", g.first) + ", M " + fmt("%g", g.second) + ": failures";
        int last = -1, first = -1;
        for (const auto& [v, r] : members) {
          const Cell& cell = rows[r].cells.at(name);
          const int failures = cell.trials - cell.successes;
          evidence += " " + std::to_string(failures) + " (" + key + " " + fmt("%g", v) + ")";
          monotone &= failures >= last;
          if (first < 0) first = failures;
          last = failures;
        }
        monotone &= last > first;
        evidence += "; ";
      }
      // Stated only where the paper's own numbers show the trend for this controller.
      if (any && paper_shows_trend(name))
        verdict(name + " MPPI fails more often as " + text + " grows", monotone,
                evidence + "confirmed means never fewer failures at a larger value, and more at the largest than at the smallest.");
    }
  };
  trend("sigma_j", "nu", "the jump amplitude Σ_J");
  trend("nu", "sigma_j", "the jump rate ν");
}

// Section VI.B's findings on the spread (Figs. 2-3 and 6), over the kept rows: low and high
// Σ_J are the smallest and largest kept, small and large M likewise.
void check_spread(const Experiment& e, Analysis& a) {
  auto verdict = [&](const std::string& finding, bool confirmed, const std::string& evidence) {
    a.spread_findings.push_back({finding, confirmed, evidence});
  };
  const auto& rows = a.rows;
  double lo_j = 1e300, hi_j = -1e300, lo_m = 1e300, hi_m = -1e300;
  for (std::size_t r = 0; r < e.rows.size(); ++r) {
    if (!e.rows[r].trajectories) continue;
    lo_j = std::min(lo_j, rows[r].sigma_j);
    hi_j = std::max(hi_j, rows[r].sigma_j);
    lo_m = std::min(lo_m, rows[r].samples);
    hi_m = std::max(hi_m, rows[r].samples);
  }
  auto kept_row = [&](double sj, double m) {
    for (std::size_t r = 0; r < e.rows.size(); ++r)
      if (e.rows[r].trajectories && rows[r].sigma_j == sj && rows[r].samples == m) return static_cast<int>(r);
    return -1;
  };
  auto tv_of = [&](int r, const std::string& name) { return rows[r].bands.at(name).total_variance; };
  if (lo_j < hi_j) {
    std::string ev;
    bool all = true;
    for (double m : {lo_m, hi_m}) {
      const int r = kept_row(lo_j, m);
      if (r < 0 || (m == hi_m && lo_m == hi_m)) continue;
      all &= tv_of(r, "old") < tv_of(r, "new");
      ev += e.rows[r].label + ": old " + fmt("%.4g", tv_of(r, "old")) + ", new " + fmt("%.4g", tv_of(r, "new")) + "; ";
    }
    if (!ev.empty()) verdict("At low jump amplitude old MPPI has (slightly) lower total variance than new (Fig. 6)", all, ev);
    const int high_small = kept_row(hi_j, lo_m);
    if (high_small >= 0)
      verdict("At high jump amplitude old MPPI's trajectories spread more than new's (Figs. 2-3)",
              tv_of(high_small, "old") > tv_of(high_small, "new"),
              e.rows[high_small].label + ": old " + fmt("%.4g", tv_of(high_small, "old")) + ", new " +
                  fmt("%.4g", tv_of(high_small, "new")) + ".");
    const int high_large = kept_row(hi_j, hi_m);
    if (high_small >= 0 && high_large >= 0 && high_large != high_small) {
      const double d_small = std::abs(tv_of(high_small, "old") - tv_of(high_small, "new"));
      const double d_large = std::abs(tv_of(high_large, "old") - tv_of(high_large, "new"));
      verdict("At high jump amplitude more samples reduce the difference in total variance (Fig. 6)", d_large < d_small,
              "|old − new| " + fmt("%.4g", d_small) + " at M " + fmt("%g", lo_m) + ", " + fmt("%.4g", d_large) +
                  " at M " + fmt("%g", hi_m) + ".");
    }
  }
  for (const std::string name : {"new", "old"}) {
    int pairs = 0, lower = 0;
    std::string evidence;
    for (std::size_t i = 0; i < e.rows.size(); ++i)
      for (std::size_t j = 0; j < e.rows.size(); ++j) {
        if (!e.rows[i].trajectories || !e.rows[j].trajectories) continue;
        if (rows[i].sigma_j != rows[j].sigma_j || rows[i].nu != rows[j].nu || !(rows[i].samples < rows[j].samples))
          continue;
        ++pairs;
        const double vi = tv_of(static_cast<int>(i), name), vj = tv_of(static_cast<int>(j), name);
        lower += vj < vi;
        evidence += e.rows[i].label + " → " + e.rows[j].label + ": " + fmt("%.4g", vi) + " → " + fmt("%.4g", vj) + "; ";
      }
    if (pairs) verdict(name + " MPPI: more samples lower the total variance", lower == pairs, evidence);
  }
}

}  // namespace

// Keyed as the episode keys the world's noise (true_system_step); the system is the trial's own
// (trial_system), so nothing here can drift from what run_trial builds.
std::vector<double> true_jump_times(const Experiment& e, int candidate, int r, int trial) {
  const Config c = trial_config(e, e.candidates.at(static_cast<std::size_t>(candidate)), e.rows[r],
                                controller_named(e, "old"), e.seed);
  const std::unique_ptr<System> system = trial_system(e, candidate, c);
  const MpcSettings s = make_mpc_settings(c, *system, static_cast<std::uint64_t>(trial));
  const NoiseSource world = reference::true_noise_source(*system, s.true_noise, c.dt);
  std::vector<double> times;
  for (int step = 0; step < s.steps; ++step)
    if (reference::draw_step_noise(world, s.true_noise.trial, 0, static_cast<std::uint64_t>(step)).jump)
      times.push_back(step * c.dt);
  return times;
}

// Fig. 1 follows the paper's story (Section VI.A: old loses the balance shortly after a jump, new
// does not) where a trial of the row tells it.
Figure1Choice choose_figure1(const Experiment& e, const Records& done, int candidate) {
  Figure1Choice f;
  if (e.figure1_row < 0) return f;
  const int r = f.row = e.figure1_row;
  auto record = [&](const char* name, int t) -> const json& { return done.at(job_key(false, r, name, t)); };
  auto success = [&](const char* name, int t) { return record(name, t)["success"].get<bool>(); };
  int pick = -1;
  for (int t = 0; t < e.trials && pick < 0; ++t) {
    if (success("old", t) || !success("new", t)) continue;
    const std::optional<double> lost = balance_lost_at(record("old", t)["outcome"].get<std::string>());
    if (!lost) continue;
    for (double s : true_jump_times(e, candidate, r, t))
      if (s >= *lost - figure1_jump_window - 1e-9 && s <= *lost + 1e-9) {
        pick = t;
        f.jump_time = s;  // the last such jump wins: the one nearest the loss
      }
    if (pick >= 0)
      f.why = "the first trial where new succeeded and old lost its balance within " + fmt("%.2g", figure1_jump_window) +
              " s after a true jump (at " + fmt("%.2f", f.jump_time) + " s)";
  }
  for (int t = 0; t < e.trials && pick < 0; ++t)
    if (!success("old", t) && success("new", t))
      pick = t, f.why = "no trial where old lost its balance within " + fmt("%.2g", figure1_jump_window) +
                        " s after a true jump and new succeeded; the first trial where old failed and new succeeded";
  for (int t = 0; t < e.trials && pick < 0; ++t)
    if (!success("old", t))
      pick = t, f.why = "no trial where old failed and new succeeded; the first trial where old failed";
  if (pick < 0) pick = 0, f.why = "old never failed in this row; trial 0";
  f.trial = pick;
  f.new_outcome = record("new", pick)["outcome"].get<std::string>();
  f.old_outcome = record("old", pick)["outcome"].get<std::string>();
  return f;
}

nlohmann::json figure1_summary(const Figure1Choice& f) {
  json j = {{"row", f.row}, {"trial", f.trial}, {"why", f.why}};
  if (f.jump_time >= 0) j["jump_time"] = f.jump_time;
  return j;
}

Analysis analyze(const Experiment& e, const fs::path& dir, const Records& done) {
  Analysis a;
  a.calibration = summarize_calibration(e, done);
  a.chosen = choose_candidate(e, a.calibration, &a.collapsed);
  a.rows.resize(e.rows.size());
  for (std::size_t r = 0; r < e.rows.size(); ++r) {
    RowAnalysis& row = a.rows[r];
    for (const auto& c : e.controllers) {
      row.cells[c.name] = cell_of(e, done, static_cast<int>(r), c.name);
      if (c.name != "old") row.vs_old[c.name] = pair_with(e, done, static_cast<int>(r), c.name, "old");
      if (!c.baseline.empty()) row.vs_baseline[c.name] = pair_with(e, done, static_cast<int>(r), c.name, c.baseline);
    }
    row.samples = setting_number(e, e.rows[r], "samples");
    row.sigma_j = setting_number(e, e.rows[r], "sigma_j");
    row.nu = setting_number(e, e.rows[r], "nu");
  }
  check_findings(e, a);
  for (std::size_t r = 0; r < e.rows.size(); ++r) {
    if (!e.rows[r].trajectories) continue;
    a.any_trajectories = true;
    for (const auto& c : e.controllers) a.rows[r].bands[c.name] = bands_of(e, dir, static_cast<int>(r), c.name);
  }
  if (a.any_trajectories) check_spread(e, a);
  a.figure1 = choose_figure1(e, done, a.chosen);
  return a;
}

}  // namespace mppi_jump::experiment
