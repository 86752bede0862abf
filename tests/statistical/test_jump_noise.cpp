// What the sampler's noise source really produces, against its exact laws (issue 3, part 1):
// jump flags (count, windows, gaps, independence), marks and diffusion noise.
//
// Every scenario builds the sampler's NoiseSource with make_sampler (L = chol(c Σ_D),
// L_J = chol(Σ_J), jump probability ν Δt) on a carrier system with p diffusion and q mark
// components, draws S x T steps with draw_step_noise, and checks them against laws computed
// test-side from the *intended* ν, Δt, c, Σ_D, Σ_J (never read back from the sampler, so that
// a planted fault in the sampler is visible). Budgets: see budget_entries.inc and docs/testing.md.
#include <gtest/gtest.h>

#include <cmath>

#include "mppi_jump/optimized/mpc.hpp"
#include "mppi_jump_test/fixtures.hpp"
#include "mppi_jump_test/statistical_test.hpp"

using namespace mppi_jump;
using namespace mppi_jump::test;

namespace {

struct Scenario {
  const char* name;
  double nu_dt;        ///< ν Δt (Δt = 0.01)
  int p, q;            ///< diffusion and mark dimensions
  double exploration;  ///< c
  int samples, steps, window;
  int kept_diffusion;
};

// ν = 0; rare jumps; 1 %; 10 %; ν Δt near its upper limit (the zero-one law needs ν Δt < 1).
constexpr Scenario kNoJumps{"NoJumps", 0.0, 3, 2, 2.5, 100, 1000, 1000, 30000};
constexpr Scenario kRare{"RareJumps", 0.001, 1, 1, 1.0, 1000, 1000, 1000, 30000};
constexpr Scenario kOnePercent{"OnePercent", 0.01, 3, 3, 2.5, 1200, 1000, 500, 30000};
constexpr Scenario kTenPercent{"TenPercent", 0.1, 2, 1, 1.5, 3000, 100, 50, 30000};
constexpr Scenario kNearLimit{"NearLimit", 0.95, 1, 3, 1.0, 400, 100, 20, 30000};

constexpr double kDt = 0.01;
constexpr double kMinExpected = 25;  // pooled-bin floor (>= 10; see docs/testing.md)

/// Number of statistical checks a scenario runs (the budget's trials).
constexpr int checks_of(const Scenario& s) {
  if (s.nu_dt == 0.0) return 4 + (s.p >= 2);
  return 18 + (s.p >= 2) + (s.q >= 2);
}

reference::Sampler make_scenario_sampler(const Scenario& s, std::uint64_t seed) {
  const LinearSystem carrier = noise_carrier(s.p, s.q);
  SamplerSettings settings;
  settings.samples = 1;
  settings.horizon = 1;
  settings.dt = kDt;
  settings.exploration = s.exploration;
  settings.sigma_d = sigma_d_of_dim(s.p);
  settings.sigma_j = sigma_j_of_dim(s.q);
  settings.jump_rate = s.nu_dt / kDt;
  settings.seed = seed;
  return reference::make_sampler(carrier, settings);
}

// Disjoint pairs (i, i + lag) in blocks of 2·lag, so that the pairs are independent: Fisher's
// exact test of the 2x2 table (first jumps, second jumps). Conditional on the margins, so it
// tests independence whatever the rate (the rate has its own checks).
struct PairTable {
  long long t[2][2] = {{0, 0}, {0, 0}};
  void add(bool first, bool second) { ++t[first][second]; }
  TestResult test() const { return fisher_exact_test(t[1][1], t[1][0], t[0][1], t[0][0]); }
};
TestResult lag_pair_test(const std::vector<char>& x, long long lag) {
  PairTable table;
  const long long n = static_cast<long long>(x.size());
  for (long long start = 0; start + 2 * lag <= n; start += 2 * lag)
    for (long long r = 0; r < lag; ++r)
      table.add(x[static_cast<std::size_t>(start + r)], x[static_cast<std::size_t>(start + r + lag)]);
  return table.test();
}

// The checks of one scenario on its draws.
void check_draws(const Scenario& s, const NoiseDraws& d, Checks& checks) {
  const double p = s.nu_dt;  // intended ν Δt
  const long long n = static_cast<long long>(s.samples) * s.steps;
  const Matrix cov_d = s.exploration * sigma_d_of_dim(s.p);
  const Matrix cov_j = sigma_j_of_dim(s.q);

  checks.require("marks zero without a jump", d.nonjump_marks_zero);
  if (p == 0.0) {
    checks.require("no jump when nu = 0", d.jump_count == 0,
                   std::to_string(d.jump_count) + " jumps in " + std::to_string(n) + " steps");
  } else {
    // Total count: Binomial(S·T, ν Δt), exact.
    checks.check("jump count", binomial_test(d.jump_count, n, p));

    // Counts per window of w steps within each sample: Binomial(w, ν Δt), chi-square.
    {
      const std::vector<double> pmf = binomial_pmf(s.window, p);
      std::vector<double> observed(pmf.size(), 0.0), expected(pmf.size());
      long long windows = 0;
      for (int m = 0; m < s.samples; ++m)
        for (int start = 0; start + s.window <= s.steps; start += s.window, ++windows) {
          int c = 0;
          for (int t = start; t < start + s.window; ++t)
            c += d.jumps[static_cast<std::size_t>(m) * s.steps + t];
          observed[static_cast<std::size_t>(c)] += 1;
        }
      for (std::size_t k = 0; k < pmf.size(); ++k) expected[k] = static_cast<double>(windows) * pmf[k];
      checks.check("window counts", chi_square_test(observed, expected, kMinExpected));
    }

    // Steps between consecutive jumps of the (i.i.d.) sample-major sequence: Geometric(ν Δt) on
    // {1, 2, ...}, chi-square on the lattice with a tail bin (not KS: ties).
    {
      std::vector<long long> gaps;
      long long last = -1;
      for (long long i = 0; i < n; ++i)
        if (d.jumps[static_cast<std::size_t>(i)]) {
          if (last >= 0) gaps.push_back(i - last);
          last = i;
        }
      const double total = static_cast<double>(gaps.size());
      int g_max = 2;
      while (total * std::pow(1.0 - p, g_max - 1) > kMinExpected && g_max < 100000) ++g_max;
      const std::vector<double> pmf = geometric_pmf_with_tail(p, g_max);
      std::vector<double> observed(pmf.size(), 0.0), expected(pmf.size());
      for (long long g : gaps) observed[static_cast<std::size_t>(std::min<long long>(g, g_max) - 1)] += 1;
      for (std::size_t k = 0; k < pmf.size(); ++k) expected[k] = total * pmf[k];
      checks.check("gaps geometric", chi_square_test(observed, expected, kMinExpected));
    }

    // Independence across steps (lags 1, 2, 5) and across samples (same step): Fisher's exact
    // test on disjoint pairs.
    checks.check("lag 1 pairs", lag_pair_test(d.jumps, 1));
    checks.check("lag 2 pairs", lag_pair_test(d.jumps, 2));
    checks.check("lag 5 pairs", lag_pair_test(d.jumps, 5));
    {
      PairTable table;
      for (int m = 0; m + 1 < s.samples; m += 2)
        for (int t = 0; t < s.steps; ++t)
          table.add(d.jumps[static_cast<std::size_t>(m) * s.steps + t],
                    d.jumps[static_cast<std::size_t>(m + 1) * s.steps + t]);
      checks.check("cross-sample pairs", table.test());
    }

    // Independence from the Gaussian stream: ε at the jump steps is still N(0, cΣ_D) (exact
    // mean and scale tests), and the mark is uncorrelated with ε (exact conditional test).
    checks.check("diffusion at jumps: mean", gaussian_mean_test(d.jump_diffusion, cov_d));
    checks.check("diffusion at jumps: scale", gaussian_scale_test(d.jump_diffusion, cov_d));
    {
      std::vector<double> a(static_cast<std::size_t>(d.jump_count)), b(a.size());
      for (long long j = 0; j < d.jump_count; ++j) {
        a[static_cast<std::size_t>(j)] = d.jump_diffusion(0, j);
        b[static_cast<std::size_t>(j)] = d.marks(0, j) / std::sqrt(cov_j(0, 0));
      }
      checks.check("marks vs diffusion", conditional_product_test(a, b));
    }

    // Marks against N(0, Σ_J).
    checks.check("marks: mean", gaussian_mean_test(d.marks, cov_j));
    checks.check("marks: scale", gaussian_scale_test(d.marks, cov_j));
    if (s.q >= 2) checks.check("marks: covariance", gaussian_covariance_test(d.marks, cov_j));
    checks.check("marks: marginal KS", gaussian_marginals_ks_test(d.marks, cov_j));
    checks.check("marks: Mahalanobis KS", mahalanobis_ks_test(d.marks, cov_j));
  }

  // Diffusion noise against N(0, c Σ_D).
  checks.check("diffusion: mean", gaussian_mean_test(d.diffusion, cov_d));
  checks.check("diffusion: scale", gaussian_scale_test(d.diffusion, cov_d));
  if (s.p >= 2) checks.check("diffusion: covariance", gaussian_covariance_test(d.diffusion, cov_d));
  checks.check("diffusion: marginal KS", gaussian_marginals_ks_test(d.diffusion, cov_d));
  checks.check("diffusion: Mahalanobis KS", mahalanobis_ks_test(d.diffusion, cov_d));
}

// The checks of one scenario on draws from `source` (possibly faulty).
void check_noise(const Scenario& s, const NoiseSource& source, Checks& checks, const NoiseFault& fault = {}) {
  check_draws(s, draw_noise(source, /*iteration=*/7, s.samples, s.steps, s.kept_diffusion, fault), checks);
}

// The same streams as the optimized kernel draws them: the records of optimized::sample_rollouts
// (S samples of T steps, iteration 7) on the carrier, with the Brownian importance noise so
// that the recorded noise is ε itself.
NoiseDraws draw_noise_optimized(const Scenario& s, std::uint64_t seed) {
  const LinearSystem carrier = noise_carrier(s.p, s.q);
  reference::Sampler sampler = make_scenario_sampler(s, seed);
  sampler.settings.samples = s.samples;
  sampler.settings.horizon = s.steps;
  sampler.settings.importance_noise = ImportanceNoise::brownian;
  const auto rollouts = optimized::sample_rollouts(carrier, sampler, Vector::Zero(s.p),
                                                   Matrix::Zero(s.p, s.steps), /*iteration=*/7);
  NoiseDraws d;
  d.samples = s.samples;
  d.steps = s.steps;
  const long long kept = std::min<long long>(s.kept_diffusion, static_cast<long long>(s.samples) * s.steps);
  d.diffusion.resize(s.p, kept);
  d.jumps.assign(static_cast<std::size_t>(s.samples) * s.steps, 0);
  std::vector<Vector> jd, mk;
  long long index = 0;
  for (const SampleRollout& r : rollouts)
    for (int t = 0; t < s.steps; ++t, ++index) {
      if (index < kept) d.diffusion.col(index) = r.noise.col(t);
      if (r.jumps[static_cast<std::size_t>(t)]) {
        d.jumps[static_cast<std::size_t>(index)] = 1;
        jd.push_back(r.noise.col(t));
        mk.push_back(r.marks.col(t));
      } else if (!r.marks.col(t).isZero(0.0)) {
        d.nonjump_marks_zero = false;
      }
    }
  d.jump_count = static_cast<long long>(jd.size());
  d.jump_diffusion.resize(s.p, d.jump_count);
  d.marks.resize(s.q, d.jump_count);
  for (long long j = 0; j < d.jump_count; ++j) {
    d.jump_diffusion.col(j) = jd[static_cast<std::size_t>(j)];
    d.marks.col(j) = mk[static_cast<std::size_t>(j)];
  }
  return d;
}

void run_optimized_scenario(const Scenario& s, std::uint64_t fixed_seed) {
  run_statistical_test(std::string("JumpNoiseOptimized.") + s.name,
                       StatisticalBudget{kCheckAlpha, checks_of(s), 0}, fixed_seed,
                       [&](std::uint64_t seed, Checks& checks) { check_draws(s, draw_noise_optimized(s, seed), checks); });
}

void run_scenario(const Scenario& s, std::uint64_t fixed_seed) {
  run_statistical_test(std::string("JumpNoise.") + s.name,
                       StatisticalBudget{kCheckAlpha, checks_of(s), 0}, fixed_seed,
                       [&](std::uint64_t seed, Checks& checks) {
                         check_noise(s, make_scenario_sampler(s, seed).noise, checks);
                       });
}

// Planted faults, applied to the sampler's NoiseSource or as a wrapper around its draws.
void run_planted(const std::string& name, const Scenario& s, std::uint64_t fixed_seed,
                 const std::vector<std::string>& must_reject,
                 const std::function<void(NoiseSource&)>& perturb, const NoiseFault& fault = {}) {
  run_power_test("JumpNoisePlanted." + name, kCheckAlpha, fixed_seed, must_reject,
                 [&](std::uint64_t seed, Checks& checks) {
                   NoiseSource source = make_scenario_sampler(s, seed).noise;
                   if (perturb) perturb(source);
                   check_noise(s, source, checks, fault);
                 });
}

}  // namespace

TEST(JumpNoise, NoJumps) { run_scenario(kNoJumps, 1001); }
TEST(JumpNoise, RareJumps) { run_scenario(kRare, 1002); }
TEST(JumpNoise, OnePercent) { run_scenario(kOnePercent, 1003); }
TEST(JumpNoise, TenPercent) { run_scenario(kTenPercent, 1004); }
TEST(JumpNoise, NearLimit) { run_scenario(kNearLimit, 1005); }

// The optimized kernel's own streams (the cross-check suite proves them bit-identical to the
// reference's; these check them against the laws directly, with their own seeds).
TEST(JumpNoiseOptimized, OnePercent) { run_optimized_scenario(kOnePercent, 1013); }
TEST(JumpNoiseOptimized, NearLimit) { run_optimized_scenario(kNearLimit, 1015); }

TEST(JumpNoise, CovariancesArePositiveDefinite) {
  for (int d = 1; d <= 3; ++d) {
    EXPECT_EQ(Eigen::LLT<Matrix>(sigma_d_of_dim(d)).info(), Eigen::Success);
    EXPECT_EQ(Eigen::LLT<Matrix>(sigma_j_of_dim(d)).info(), Eigen::Success);
  }
}

// --- planted errors: the same procedure must reject ---------------------------------------

TEST(JumpNoisePlanted, RateTenPercentHighAtOnePercent) {
  run_planted("RateTenPercentHighAtOnePercent", kOnePercent, 2001, {"jump count"},
              [](NoiseSource& s) { s.jump_probability *= 1.1; });
}
TEST(JumpNoisePlanted, RateTenPercentLowAtTenPercent) {
  run_planted("RateTenPercentLowAtTenPercent", kTenPercent, 2002, {"jump count"},
              [](NoiseSource& s) { s.jump_probability *= 0.9; });
}
TEST(JumpNoisePlanted, RateTenPercentLowNearLimit) {
  run_planted("RateTenPercentLowNearLimit", kNearLimit, 2003, {"jump count", "window counts"},
              [](NoiseSource& s) { s.jump_probability *= 0.9; });
}
TEST(JumpNoisePlanted, RateFiftyPercentHighWhenRare) {
  // 10 % is below this scenario's resolution (about 1000 jumps; see docs/testing.md).
  run_planted("RateFiftyPercentHighWhenRare", kRare, 2004, {"jump count"},
              [](NoiseSource& s) { s.jump_probability *= 1.5; });
}
TEST(JumpNoisePlanted, MarkVarianceTenPercentHigh) {
  for (const Scenario* s : {&kTenPercent, &kNearLimit})
    run_planted(std::string("MarkVarianceTenPercentHigh.") + s->name, *s, 2005, {"marks: scale"},
                [](NoiseSource& n) { n.mark_cholesky *= std::sqrt(1.1); });
}
TEST(JumpNoisePlanted, MarksNotCentred) {
  // Every mark shifted by 0.1 of its standard deviation.
  for (const Scenario* s : {&kTenPercent, &kOnePercent}) {
    const Vector shift = 0.1 * sigma_j_of_dim(s->q).diagonal().cwiseSqrt();
    run_planted(std::string("MarksNotCentred.") + s->name, *s, 2006, {"marks: mean"}, {},
                [shift](StepNoise& noise, std::uint64_t, std::uint64_t) {
                  if (noise.jump) noise.mark += shift;
                });
  }
}
TEST(JumpNoisePlanted, DiffusionVarianceTenPercentHigh) {
  for (const Scenario* s : {&kTenPercent, &kOnePercent, &kNoJumps})
    run_planted(std::string("DiffusionVarianceTenPercentHigh.") + s->name, *s, 2007,
                {"diffusion: scale"}, [](NoiseSource& n) { n.diffusion_cholesky *= std::sqrt(1.1); });
}
TEST(JumpNoisePlanted, DiffusionNotCentred) {
  for (const Scenario* s : {&kTenPercent, &kNoJumps}) {
    const Vector shift = 0.1 * (s->exploration * sigma_d_of_dim(s->p)).diagonal().cwiseSqrt();
    run_planted(std::string("DiffusionNotCentred.") + s->name, *s, 2008, {"diffusion: mean"}, {},
                [shift](StepNoise& noise, std::uint64_t, std::uint64_t) { noise.diffusion += shift; });
  }
}
TEST(JumpNoisePlanted, MarkSignFollowsTheGaussian) {
  // Marks |ε_J| sign(ε₁): still N(0, Σ_J) marginally and centred, but tied to the Gaussian stream.
  run_planted("MarkSignFollowsTheGaussian", kTenPercent, 2009, {"marks vs diffusion"}, {},
              [](StepNoise& noise, std::uint64_t, std::uint64_t) {
                if (noise.jump) noise.mark[0] = std::abs(noise.mark[0]) * (noise.diffusion[0] < 0 ? -1 : 1);
              });
}
TEST(JumpNoisePlanted, ClusteredJumps) {
  // A jump in step t also forces one in step t + 1 with probability 1/2 (same sample).
  const Scenario s = kTenPercent;
  run_power_test("JumpNoisePlanted.ClusteredJumps", kCheckAlpha, 2010, {"lag 1 pairs", "gaps geometric"},
                 [&](std::uint64_t seed, Checks& checks) {
                   const NoiseSource source = make_scenario_sampler(s, seed).noise;
                   check_noise(s, source, checks, [&](StepNoise& noise, std::uint64_t m, std::uint64_t t) {
                     if (t == 0 || noise.jump) return;
                     const StepNoise previous = reference::draw_step_noise(source, 7, m, t - 1);
                     if (previous.jump && reference::uniform01(NoiseKey{seed, Purpose::test, 7, m, t}) < 0.5) {
                       noise.jump = true;
                       noise.mark = source.mark_cholesky *
                                    reference::standard_normals(NoiseKey{seed, Purpose::test, 8, m, t},
                                                                source.mark_cholesky.cols());
                     }
                   });
                 });
}
