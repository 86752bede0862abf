// The test-only statistics themselves, against values from Boost.Math and hand computation.
#include <gtest/gtest.h>

#include <cmath>

#include <boost/math/distributions/chi_squared.hpp>

#include "mppi_jump_test/stats.hpp"

using namespace mppi_jump::test;

TEST(SupportStats, PoolingReachesTheFloorAndKeepsTotals) {
  const std::vector<double> o{1, 2, 30, 4, 5, 6}, e{2, 3, 28, 5, 4, 6};
  const PooledBins b = pool_bins(o, e, 10);
  ASSERT_EQ(b.expected.size(), 2u);
  EXPECT_DOUBLE_EQ(b.expected[0], 33);
  EXPECT_DOUBLE_EQ(b.observed[0], 33);
  EXPECT_DOUBLE_EQ(b.expected[1], 15);  // the short remainder joins the last bin
  EXPECT_DOUBLE_EQ(b.observed[1], 15);
}

TEST(SupportStats, ChiSquareAgainstBoost) {
  const std::vector<double> o{40, 60}, e{50, 50};
  const TestResult r = chi_square_test(o, e, 10);
  EXPECT_DOUBLE_EQ(r.statistic, 4.0);
  EXPECT_DOUBLE_EQ(r.dof, 1.0);
  EXPECT_NEAR(r.p_value, std::erfc(2.0 / std::sqrt(2.0)), 1e-12);  // χ²₁ = Z²
}

TEST(SupportStats, BinomialExactTwoSided) {
  // n = 10, p = 1/2, k = 0: 2 · 2⁻¹⁰.
  EXPECT_NEAR(binomial_test(0, 10, 0.5).p_value, 2.0 / 1024, 1e-15);
  EXPECT_DOUBLE_EQ(binomial_test(5, 10, 0.5).p_value, 1.0);
  EXPECT_DOUBLE_EQ(binomial_test(0, 10, 0.0).p_value, 1.0);
  EXPECT_DOUBLE_EQ(binomial_test(1, 10, 0.0).p_value, 0.0);
}

TEST(SupportStats, KolmogorovTailAndStatistic) {
  // One point at the median of U(0,1): D = 1/2.
  const TestResult r = ks_test({0.5}, [](double x) { return x; });
  EXPECT_DOUBLE_EQ(r.statistic, 0.5);
  // Q(1.36) ≈ 0.049 (the classical 5 % point), checked through a sample large enough.
  std::vector<double> grid;
  for (int i = 0; i < 10000; ++i) grid.push_back((i + 0.5) / 10000);
  EXPECT_GT(ks_test(grid, [](double x) { return x; }).p_value, 0.999);
  std::vector<double> shifted;
  for (double g : grid) shifted.push_back(0.9 * g);
  EXPECT_LT(ks_test(shifted, [](double x) { return std::min(1.0, x); }).p_value, 1e-50);
}

TEST(SupportStats, GaussianMomentTestsAreExactChiSquares) {
  Eigen::MatrixXd x(2, 2);
  x << 1, -1, 2, 0;
  const Eigen::MatrixXd s = Eigen::MatrixXd::Identity(2, 2);
  EXPECT_DOUBLE_EQ(gaussian_scale_test(x, s).statistic, 6.0);
  EXPECT_DOUBLE_EQ(gaussian_mean_test(x, s).statistic, 2.0 * (0.0 + 1.0));
  EXPECT_NEAR(gaussian_mean_test(x, s).p_value, std::exp(-1.0), 1e-12);  // χ²₂ tail e^{−x/2}
}

TEST(SupportStats, FisherExactAgainstHandComputation) {
  // Table [[1, 0], [0, 1]]: hypergeometric with N = 2, n = K = 1; P(A = 1) = 1/2 -> p = 1.
  EXPECT_DOUBLE_EQ(fisher_exact_test(1, 0, 0, 1).p_value, 1.0);
  // [[3, 0], [0, 3]]: P(A = 3) = 1/C(6,3) = 1/20, two-sided 2/20.
  EXPECT_NEAR(fisher_exact_test(3, 0, 0, 3).p_value, 0.1, 1e-12);
}

TEST(SupportStats, GeometricPmfSumsToOne) {
  const auto pmf = geometric_pmf_with_tail(0.3, 12);
  double s = 0;
  for (double v : pmf) s += v;
  EXPECT_NEAR(s, 1.0, 1e-14);
  EXPECT_DOUBLE_EQ(pmf[0], 0.3);
}
