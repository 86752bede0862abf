#pragma once
/// How every statistical test of the suite runs, and what it may cost in false failures.
///
/// A statistical test is a procedure `(seed, Checks&)` that draws its data from fixed
/// counter-based streams keyed by `seed` and records one or more hypothesis checks, each a
/// p-value. A check fails when p < α. The test's false-failure budget is stated in code as a
/// StatisticalBudget {α per check, trials = number of checks, allowed failures = 0}; by the
/// union bound the test fails falsely with probability at most trials · α. The suite's
/// whole budget (the sum over tests, kSuiteBudget in budget_table.hpp) is at most 1e-6.
///
/// Seeds are fixed: an ordinary run uses the test's fixed seed. The environment variable
/// MPPI_JUMP_STAT_SEEDS=K reruns the procedure over K fresh seeds (derived from the fixed
/// one by SplitMix64) and prints, for every check, how many seeds failed at the budgeted α
/// (and, as a calibration of the p-values, how many fell below 1e-2 and 1e-3) against the
/// expected numbers. The test then fails only if some check failed more often than a
/// Binomial(K, α) count reaches with probability 1e-6. MPPI_JUMP_STAT_LOG=path appends
/// one tab-separated line per check to `path`.
///
/// Planted-error (power) tests use run_power_test: the same procedure on a deliberately
/// broken sampler or update law must reject. With MPPI_JUMP_POWER_SEEDS=K they are rerun
/// over K seeds and the observed power is printed.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "mppi_jump_test/stats.hpp"

namespace mppi_jump::test {

/// α per check, number of checks (trials), failures allowed (0 everywhere in this suite).
struct StatisticalBudget {
  double alpha = 5e-9;
  int trials = 1;
  int allowed_failures = 0;
  /// Union bound on P(more than allowed_failures of the trials fail) when allowed_failures = 0;
  /// for allowed_failures > 0 the Binomial(trials, α) tail (independent trials).
  double false_failure_probability() const;
};

/// The α every check of the suite uses: two-sided z threshold 5.85.
inline constexpr double kCheckAlpha = 5e-9;

struct CheckRecord {
  std::string name;
  TestResult result;
  bool deterministic = false;  ///< a `require`: cannot fail by chance, not counted as a trial
};

class Checks {
 public:
  /// Records a check (its p-value is judged against the test's α by the runner).
  void check(const std::string& name, const TestResult& result);
  /// A deterministic requirement inside a statistical procedure (p = 0 if violated); it cannot
  /// fail by chance, so it is not one of the budget's trials.
  void require(const std::string& name, bool ok, const std::string& detail = "");
  const std::vector<CheckRecord>& records() const { return records_; }
  int statistical_checks() const;

 private:
  std::vector<CheckRecord> records_;
};

using Procedure = std::function<void(std::uint64_t seed, Checks&)>;

/// Seed k (k = 0, 1, ...) of the fresh-seed reruns: SplitMix64 of (fixed_seed, k).
std::uint64_t fresh_seed(std::uint64_t fixed_seed, std::uint64_t k);
/// K from the environment variable `name` (0 when unset or invalid).
int seeds_from_environment(const char* name);

/// Runs a statistical test under gtest: once at `fixed_seed`, or over K fresh seeds when
/// MPPI_JUMP_STAT_SEEDS=K. `name` must appear in kSuiteBudget with the same number of checks
/// and α (so the budget table in code and docs cannot drift from what runs).
void run_statistical_test(const std::string& name, const StatisticalBudget& budget,
                          std::uint64_t fixed_seed, const Procedure& procedure);

/// Runs a planted-error test: every check named in `must_reject` must have p < α at the fixed
/// seed (and the printed power over MPPI_JUMP_POWER_SEEDS=K seeds is the fraction of seeds on
/// which it did). The design power of each planted check is stated in docs/testing.md.
void run_power_test(const std::string& name, double alpha, std::uint64_t fixed_seed,
                    const std::vector<std::string>& must_reject, const Procedure& procedure);

}  // namespace mppi_jump::test
