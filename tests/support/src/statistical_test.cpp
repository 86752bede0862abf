#include "mppi_jump_test/statistical_test.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include <boost/math/distributions/binomial.hpp>

#include "mppi_jump_test/budget_table.hpp"

namespace mppi_jump::test {

double StatisticalBudget::false_failure_probability() const {
  if (allowed_failures <= 0) return std::min(1.0, trials * alpha);
  if (allowed_failures >= trials) return 0.0;
  const boost::math::binomial d(trials, alpha);
  return boost::math::cdf(boost::math::complement(d, allowed_failures));
}

void Checks::check(const std::string& name, const TestResult& result) {
  records_.push_back({name, result});
}

void Checks::require(const std::string& name, bool ok, const std::string& detail) {
  TestResult r;
  r.p_value = ok ? 1.0 : 0.0;
  r.detail = (ok ? "holds" : "VIOLATED") + (detail.empty() ? std::string() : ": " + detail);
  records_.push_back({name, r, true});
}

int Checks::statistical_checks() const {
  int n = 0;
  for (const auto& r : records_) n += !r.deterministic;
  return n;
}

std::uint64_t fresh_seed(std::uint64_t fixed_seed, std::uint64_t k) {
  std::uint64_t z = fixed_seed + 0x9E3779B97F4A7C15ull * (k + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

int seeds_from_environment(const char* name) {
  const char* v = std::getenv(name);
  if (!v || !*v) return 0;
  char* end = nullptr;
  const long k = std::strtol(v, &end, 10);
  if (*end != '\0' || k < 0) return 0;
  return static_cast<int>(k);
}

namespace {

const BudgetEntry* find_budget(const std::string& name) {
  for (const auto& e : kSuiteBudget)
    if (e.test == name) return &e;
  return nullptr;
}

struct Tally {
  int failures = 0, below_1e2 = 0, below_1e3 = 0, runs = 0;
  double min_p = 1.0;
  bool deterministic = false;
};

// The largest failure count a Binomial(K, alpha) exceeds with probability <= 1e-6.
int allowed_failures_over_seeds(int K, double alpha) {
  const boost::math::binomial d(K, alpha);
  for (int a = 0; a < K; ++a)
    if (boost::math::cdf(boost::math::complement(d, a)) <= 1e-6) return a;
  return K;
}

void append_log(const std::string& line) {
  const char* path = std::getenv("MPPI_JUMP_STAT_LOG");
  if (!path || !*path) return;
  std::ofstream out(path, std::ios::app);
  out << line << '\n';
}

}  // namespace

void run_statistical_test(const std::string& name, const StatisticalBudget& budget,
                          std::uint64_t fixed_seed, const Procedure& procedure) {
  const BudgetEntry* entry = find_budget(name);
  ASSERT_NE(entry, nullptr) << name << " is not in kSuiteBudget (budget_entries.inc)";
  ASSERT_EQ(entry->checks, budget.trials) << name << ": budget table and test disagree on trials";
  ASSERT_EQ(entry->alpha, budget.alpha) << name << ": budget table and test disagree on alpha";
  ASSERT_EQ(budget.allowed_failures, 0);

  const int K = seeds_from_environment("MPPI_JUMP_STAT_SEEDS");
  if (K == 0) {
    Checks checks;
    procedure(fixed_seed, checks);
    EXPECT_EQ(checks.statistical_checks(), budget.trials)
        << name << " ran a different number of checks than its budget states";
    for (const auto& r : checks.records()) {
      EXPECT_GE(r.result.p_value, r.deterministic ? 0.5 : budget.alpha)
          << name << " / " << r.name << " rejected (p = " << r.result.p_value
          << ", alpha = " << budget.alpha << "): " << r.result.detail;
      std::printf("  [check] %-28s p = %-12.4g %s\n", r.name.c_str(), r.result.p_value,
                  r.result.detail.c_str());
    }
    return;
  }

  std::map<std::string, Tally> tally;
  std::vector<std::string> order;
  const auto start = std::chrono::steady_clock::now();
  for (int k = 0; k < K; ++k) {
    Checks checks;
    procedure(fresh_seed(fixed_seed, static_cast<std::uint64_t>(k)), checks);
    for (const auto& r : checks.records()) {
      if (!tally.count(r.name)) order.push_back(r.name);
      Tally& t = tally[r.name];
      ++t.runs;
      t.deterministic = r.deterministic;
      const double p = r.result.p_value;
      t.min_p = std::min(t.min_p, p);
      if (p < (r.deterministic ? 0.5 : budget.alpha)) ++t.failures;
      if (p < 1e-2) ++t.below_1e2;
      if (p < 1e-3) ++t.below_1e3;
    }
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const int allowed = allowed_failures_over_seeds(K, budget.alpha);
  int total_failures = 0;
  std::printf("[stat-seeds] %s: K = %d seeds, alpha = %g per check, %zu checks, %.1f s\n",
              name.c_str(), K, budget.alpha, order.size(), seconds);
  for (const auto& check : order) {
    const Tally& t = tally[check];
    total_failures += t.failures;
    std::printf("[stat-seeds]   %-28s failures %d/%d (expected %.2g)  p<1e-2: %d (exp %.1f)"
                "  p<1e-3: %d (exp %.1f)  min p %.3g\n",
                check.c_str(), t.failures, t.runs, t.runs * budget.alpha, t.below_1e2,
                t.runs * 1e-2, t.below_1e3, t.runs * 1e-3, t.min_p);
    std::ostringstream line;
    line << name << '\t' << check << '\t' << t.runs << '\t' << t.failures << '\t' << budget.alpha
         << '\t' << t.below_1e2 << '\t' << t.below_1e3 << '\t' << t.min_p << '\t' << seconds;
    append_log(line.str());
    EXPECT_LE(t.failures, t.deterministic ? 0 : allowed) << name << " / " << check << " failed on " << t.failures
                                   << " of " << K << " seeds at alpha " << budget.alpha;
  }
  std::printf("[stat-seeds] %s: observed failure rate %d/%d = %.3g per run; budget %.3g per run\n",
              name.c_str(), total_failures, K, static_cast<double>(total_failures) / K,
              budget.false_failure_probability());
}

void run_power_test(const std::string& name, double alpha, std::uint64_t fixed_seed,
                    const std::vector<std::string>& must_reject, const Procedure& procedure) {
  const int K = seeds_from_environment("MPPI_JUMP_POWER_SEEDS");
  const int runs = std::max(1, K);
  std::map<std::string, int> rejections;
  for (int k = 0; k < runs; ++k) {
    const std::uint64_t seed = K == 0 ? fixed_seed : fresh_seed(fixed_seed, static_cast<std::uint64_t>(k));
    Checks checks;
    procedure(seed, checks);
    for (const auto& wanted : must_reject) {
      const auto it = std::find_if(checks.records().begin(), checks.records().end(),
                                   [&](const CheckRecord& r) { return r.name == wanted; });
      ASSERT_NE(it, checks.records().end()) << name << ": no check named " << wanted;
      const bool rejected = it->result.p_value < alpha;
      rejections[wanted] += rejected;
      if (K == 0) {
        EXPECT_TRUE(rejected) << name << ": the planted error was NOT caught by " << wanted
                              << " (p = " << it->result.p_value << ", alpha = " << alpha
                              << "): " << it->result.detail;
        std::printf("  [planted] %-28s p = %-12.4g %s\n", wanted.c_str(), it->result.p_value,
                    it->result.detail.c_str());
      }
    }
  }
  if (K > 0) {
    for (const auto& wanted : must_reject) {
      std::printf("[power-seeds] %s / %s: rejected on %d of %d seeds\n", name.c_str(),
                  wanted.c_str(), rejections[wanted], K);
      std::ostringstream line;
      line << "POWER\t" << name << '\t' << wanted << '\t' << K << '\t' << rejections[wanted];
      append_log(line.str());
      EXPECT_EQ(rejections[wanted], K) << name << " / " << wanted << " missed the planted error";
    }
  }
}

}  // namespace mppi_jump::test
