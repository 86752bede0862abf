// The statistics `compare` prints, against known values and, for generated tables, against an
// exact rational recomputation (RapidCheck): the exact McNemar p-value and the Wilson interval.
#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include <cmath>

#include "mppi_jump/engine/statistics.hpp"

using namespace mppi_jump::engine;

TEST(CompareStatistics, McNemarKnownValues) {
  EXPECT_DOUBLE_EQ(mcnemar_p_value(5, 0), 0.0625);   // 2 · 2⁻⁵
  EXPECT_DOUBLE_EQ(mcnemar_p_value(0, 5), 0.0625);
  EXPECT_DOUBLE_EQ(mcnemar_p_value(1, 6), 0.125);    // 2 · (1 + 7) / 2⁷
  EXPECT_DOUBLE_EQ(mcnemar_p_value(0, 0), 1.0);      // no discordant pair
  EXPECT_DOUBLE_EQ(mcnemar_p_value(3, 3), 1.0);      // capped
  EXPECT_NEAR(mcnemar_p_value(2, 10), 2.0 * (1 + 12 + 66) / 4096.0, 1e-15);
}

TEST(CompareStatistics, WilsonKnownValues) {
  const auto [lo0, hi0] = wilson_interval(0, 4);
  EXPECT_EQ(lo0, 0.0);
  EXPECT_NEAR(hi0, 0.4899, 1e-4);
  const auto [lo4, hi4] = wilson_interval(4, 4);
  EXPECT_NEAR(lo4, 0.5101, 1e-4);
  EXPECT_EQ(hi4, 1.0);
  const auto [lo5, hi5] = wilson_interval(5, 10);
  EXPECT_NEAR(lo5, 0.2366, 1e-4);
  EXPECT_NEAR(hi5, 0.7634, 1e-4);
  const auto [lo1, hi1] = wilson_interval(1, 1);  // the README's one-trial line: [0.21, 1.00]
  EXPECT_NEAR(lo1, 0.2065, 1e-4);
  EXPECT_EQ(hi1, 1.0);
}

// 2·Σ_{k ≤ min(b,c)} C(n, k) / 2ⁿ by exact integer arithmetic (n ≤ 60), independent of Boost.
RC_GTEST_PROP(CompareStatisticsProperty, McNemarEqualsTheExactBinomialSum, ()) {
  const int b = *rc::gen::inRange(0, 31), c = *rc::gen::inRange(0, 31);
  const int n = b + c;
  unsigned long long choose = 1, tail = 0;
  for (int k = 0; k <= std::min(b, c); ++k) {
    tail += choose;
    choose = choose * static_cast<unsigned long long>(n - k) / static_cast<unsigned long long>(k + 1);
  }
  const double exact = n == 0 ? 1.0 : std::min(1.0, 2.0 * static_cast<double>(tail) / std::ldexp(1.0, n));
  RC_ASSERT(std::abs(mcnemar_p_value(b, c) - exact) <= 1e-12 * std::max(exact, 1e-300) + 1e-300);
}

// The Wilson endpoints are the roots of (p̂ − π)² = z² π (1 − π) / n (clipped to [0, 1]) and
// bracket p̂.
RC_GTEST_PROP(CompareStatisticsProperty, WilsonEndpointsSolveTheScoreEquation, ()) {
  const int n = *rc::gen::inRange(1, 2000);
  const int k = *rc::gen::inRange(0, n + 1);
  const double z = 1.959963984540054, p = static_cast<double>(k) / n;
  const auto [lo, hi] = wilson_interval(k, n);
  RC_ASSERT(lo <= p && p <= hi);
  for (double pi : {lo, hi}) {
    if (pi == 0.0 || pi == 1.0) continue;  // clipped
    const double residual = (p - pi) * (p - pi) - z * z * pi * (1 - pi) / n;
    RC_ASSERT(std::abs(residual) < 1e-12);
  }
}
