// The zero-one jump law (Section IV.B, Section V, Algorithm 1), exactly via Boost.Math.
//
// Algorithm 1 draws at most one jump per step with probability ν Δt. The true count of a step
// is Poisson(ν Δt); over a horizon of N steps Algorithm 1's count is Binomial(N, ν Δt) against
// the true Poisson(ν N Δt). Claims (all computed exactly from the pmfs, no sampling):
//   P(≥ 2 jumps in a step) = 1 − e^{−x}(1 + x) ∈ [x²/2 − x³/3, x²/2], x = ν Δt;
//   |P(≥ 1 jump) − ν Δt| ≤ x²/2;     TV(Bernoulli(x), Poisson(x)) ≤ x²;
//   TV(Binomial(N, p), Poisson(N p)) ≤ (1 − e^{−Np}) p ≤ p      (Barbour–Hall).
#include <gtest/gtest.h>

#include <boost/math/distributions/binomial.hpp>
#include <boost/math/distributions/poisson.hpp>

#include <cmath>
#include <vector>

namespace {

using boost::math::binomial;
using boost::math::poisson;

const std::vector<double> kRates = {0.1, 0.2, 0.25, 0.5};          // ν of Tables I and II
const std::vector<double> kSteps = {0.001, 0.005, 0.01, 0.02, 0.05};  // Δt

TEST(ZeroOneJumpLaw, TwoOrMoreJumpsIsSecondOrder) {
  for (double x : {1e-5, 1e-4, 1e-3, 0.01, 0.025, 0.1, 0.3, 1.0}) {
    const poisson pois(x);
    const double p2 = cdf(complement(pois, 1.0));  // P(N ≥ 2), no cancellation
    EXPECT_LE(p2, 0.5 * x * x * (1 + 1e-12)) << x;
    EXPECT_GE(p2, 0.5 * x * x - x * x * x / 3 - 1e-300) << x;
    if (x <= 0.01) {
      EXPECT_NEAR(p2 / (0.5 * x * x), 1.0, x) << x;  // relative error O(x)
    }
  }
}

TEST(ZeroOneJumpLaw, JumpProbabilityAndTotalVariationPerStep) {
  for (double nu : kRates)
    for (double dt : kSteps) {
      const double x = nu * dt;
      const poisson pois(x);
      const double p1 = cdf(complement(pois, 0.0));  // P(N ≥ 1) = 1 − e^{−x}
      EXPECT_LE(std::abs(p1 - x), 0.5 * x * x * (1 + 1e-12));
      // TV(Bernoulli(x), Poisson(x)) = ½ (|P0 − (1−x)| + |P1 − x| + P(N ≥ 2))
      const double tv = 0.5 * (std::abs(pdf(pois, 0.0) - (1 - x)) + std::abs(pdf(pois, 1.0) - x) +
                               cdf(complement(pois, 1.0)));
      EXPECT_LE(tv, x * x) << "nu " << nu << " dt " << dt;
    }
}

double tv_binomial_poisson(int n, double p) {
  const binomial bin(n, p);
  const poisson pois(n * p);
  double tv = 0;
  for (int k = 0; k <= n; ++k) tv += std::abs(pdf(bin, k) - pdf(pois, k));
  tv += cdf(complement(pois, static_cast<double>(n)));  // Poisson mass beyond n
  return 0.5 * tv;
}

TEST(ZeroOneJumpLaw, HorizonCountBinomialAgainstPoisson) {
  for (double nu : kRates)
    for (double dt : kSteps)
      for (int n : {10, 50, 100, 250}) {
        const double p = nu * dt;
        const double tv = tv_binomial_poisson(n, p);
        const double barbour_hall = (1 - std::exp(-n * p)) * p;
        EXPECT_LE(tv, barbour_hall * (1 + 1e-9) + 1e-15) << "nu " << nu << " dt " << dt << " N " << n;
        EXPECT_LE(tv, p);
      }
  // and far outside the paper's regime, where the bound is still claimed
  for (double p : {0.05, 0.1, 0.3, 0.5})
    for (int n : {1, 2, 5, 20, 100}) EXPECT_LE(tv_binomial_poisson(n, p), p) << p << " " << n;
}

TEST(ZeroOneJumpLaw, MeanCountMatchesExactly) {
  // E[dP] = ν dt (Section II) is kept exactly by Algorithm 1's timer, E[Bernoulli(ν Δt)] = ν Δt,
  // hence also the jump covariance ν Δt Σ_J per step (proofs/symbolic/e06_jump_scaling_algorithm1.py).
  for (double nu : kRates)
    for (double dt : kSteps) {
      const double x = nu * dt;
      EXPECT_DOUBLE_EQ(mean(binomial(1, x)), mean(poisson(x)));
      EXPECT_NEAR(mean(binomial(100, x)), mean(poisson(100 * x)), 1e-12);
    }
}

}  // namespace
