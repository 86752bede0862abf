// The zero-one jump law against the compound Poisson process it approximates (issue 3, part 1).
//
// Per step the compound Poisson process has N ~ Poisson(νΔt) jumps; the zero-one law records
// I ~ Bernoulli(νΔt). We couple the two on the sampler's own jump timer U (reconstructed from the
// documented stream, and checked to be what decides the flag: I = [U < νΔt]): N is the
// Poisson(νΔt) quantile of 1 − U, so N ≥ 1 exactly when U < 1 − e^{−νΔt}. Then
//   jumps lost by the zero-one law per step  E(N − 1)⁺ = νΔt − 1 + e^{−νΔt}        ≈ (νΔt)²/2,
//   steps with two or more Poisson jumps      P(N ≥ 2) = 1 − e^{−νΔt}(1 + νΔt)    ≈ (νΔt)²/2,
//   extra zero-one jumps (I = 1, N = 0)       P = νΔt − 1 + e^{−νΔt}               ≈ (νΔt)²/2,
// so the mean counts agree (E I = E N) and the difference in jump counts per step is
// (νΔt)²/2 (1 + O(νΔt)). The two count tests are exact binomial tests. At νΔt = 0.1 the
// difference is also measured against an independent compound Poisson path (exponential
// inter-arrival times from the test stream): occupied steps fall short of the sampler's jump
// count by νΔt − 1 + e^{−νΔt} per step.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "mppi_jump_test/fixtures.hpp"
#include "mppi_jump_test/statistical_test.hpp"

using namespace mppi_jump;
using namespace mppi_jump::test;

namespace {

constexpr double kDt = 0.01;
constexpr int kChecks = 7;
constexpr std::uint64_t kIteration = 3;

struct Level {
  double nu_dt;
  int samples;  // x 1000 steps
};
constexpr Level kLevels[] = {{0.001, 1000}, {0.01, 1000}, {0.1, 500}};

int poisson_quantile(double v, double mean) {
  double pk = std::exp(-mean), f = pk;
  int k = 0;
  while (v > f && k < 60) {
    ++k;
    pk *= mean / k;
    f += pk;
  }
  return k;
}

NoiseSource level_source(double nu_dt, std::uint64_t seed) {
  SamplerSettings settings;
  settings.samples = 1;
  settings.horizon = 1;
  settings.dt = kDt;
  settings.sigma_d = sigma_d_of_dim(1);
  settings.sigma_j = sigma_j_of_dim(1);
  settings.jump_rate = nu_dt / kDt;
  settings.seed = seed;
  return reference::make_sampler(noise_carrier(1, 1), settings).noise;
}

void check_level(const Level& level, const NoiseSource& source, std::uint64_t seed, Checks& checks) {
  const double p = level.nu_dt;
  const std::string tag = " (nu dt = " + std::to_string(p).substr(0, 5) + ")";
  const long long n = static_cast<long long>(level.samples) * 1000;
  long long zero_one = 0, poisson = 0, multi = 0, extra = 0, lost = 0;
  bool flag_is_timer = true;
  std::vector<char> flags;
  flags.reserve(static_cast<std::size_t>(n));
  for (int m = 0; m < level.samples; ++m)
    for (int t = 0; t < 1000; ++t) {
      const StepNoise noise = reference::draw_step_noise(source, kIteration, m, t);
      const double u = reference::uniform01(NoiseKey{seed, Purpose::sampling_jump_time, kIteration,
                                                     static_cast<std::uint64_t>(m), static_cast<std::uint64_t>(t)});
      flag_is_timer = flag_is_timer && (noise.jump == (u < p));
      const int k = poisson_quantile(1.0 - u, p);
      zero_one += noise.jump;
      poisson += k;
      multi += k >= 2;
      extra += noise.jump && k == 0;
      lost += std::max(k - 1, 0);
      flags.push_back(noise.jump);
    }
  const double delta = p - 1.0 + std::exp(-p);  // exact, ≈ p²/2
  checks.require("flag is U < nu dt" + tag, flag_is_timer);
  checks.require("closed form within p^3/6 of p^2/2" + tag, std::abs(delta - p * p / 2) <= p * p * p / 6);
  TestResult m = binomial_test(multi, n, 1.0 - std::exp(-p) * (1.0 + p));
  TestResult e = binomial_test(extra, n, delta);
  std::ostringstream s;
  s << "; per step: jumps lost " << static_cast<double>(lost) / n << ", zero-one minus Poisson "
    << static_cast<double>(zero_one - poisson) / n << ", (nu dt)^2/2 = " << p * p / 2;
  m.detail += s.str();
  e.detail += s.str();
  checks.check("multi-jump steps" + tag, m);
  checks.check("extra zero-one jumps" + tag, e);

  if (p == 0.1) {
    // An independent compound Poisson path: exponential inter-arrival times of rate ν, from the
    // test stream; count the steps holding at least one arrival.
    const double nu = p / kDt, horizon = n * kDt;
    long long occupied = 0, last_step = -1;
    double time = 0;
    for (std::uint64_t i = 0;; ++i) {
      time += -std::log(reference::uniform01(NoiseKey{seed, Purpose::test, 11, 0, i})) / nu;
      if (time >= horizon) break;
      const long long step = static_cast<long long>(time / kDt);
      if (step != last_step) ++occupied;
      last_step = step;
    }
    const double q = 1.0 - std::exp(-p);
    const double sd = std::sqrt(n * (p * (1 - p) + q * (1 - q)));
    TestResult z = normal_z_test((zero_one - occupied - n * delta) / sd,
                                 "sampler jumps minus occupied Poisson steps");
    std::ostringstream d;
    d << "; measured " << static_cast<double>(zero_one - occupied) / n << " per step, theory "
      << delta << ", (nu dt)^2/2 = " << p * p / 2;
    z.detail += d.str();
    checks.check("against a Poisson path" + tag, z);
  }
}

void check_all(std::uint64_t seed, Checks& checks, const std::function<void(NoiseSource&, double)>& fault) {
  for (const Level& level : kLevels) {
    NoiseSource source = level_source(level.nu_dt, seed);
    if (fault) fault(source, level.nu_dt);
    check_level(level, source, seed, checks);
  }
}

}  // namespace

TEST(ZeroOneLaw, AgainstCompoundPoisson) {
  run_statistical_test("ZeroOneLaw.AgainstCompoundPoisson", StatisticalBudget{kCheckAlpha, kChecks, 0}, 4001,
                       [](std::uint64_t seed, Checks& checks) { check_all(seed, checks, {}); });
}

TEST(ZeroOneLawPlanted, PoissonMatchedProbability) {
  // A sampler that fires with 1 − e^{−νΔt} (the Poisson probability of at least one jump)
  // instead of νΔt has no extra zero-one jumps and loses the (νΔt)²/2 per step.
  run_power_test("ZeroOneLawPlanted.PoissonMatchedProbability", kCheckAlpha, 4101,
                 {"extra zero-one jumps (nu dt = 0.010)", "extra zero-one jumps (nu dt = 0.100)"},
                 [](std::uint64_t seed, Checks& checks) {
                   check_all(seed, checks, [](NoiseSource& s, double p) { s.jump_probability = 1.0 - std::exp(-p); });
                 });
}
