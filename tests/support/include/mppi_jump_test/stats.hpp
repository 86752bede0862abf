#pragma once
/// Test-only statistics (never linked into product code): goodness-of-fit and moment tests
/// whose null distributions come from Boost.Math (the oracle, as in Stan math's tests).
///
/// Every procedure returns a TestResult with a p-value: the probability, under the null
/// hypothesis, of a statistic at least as extreme as the one observed. A statistical test
/// (see statistical_test.hpp) compares it with its budgeted α.
///
/// Exact procedures (no approximation in the null law): binomial_test, gaussian_mean_test,
/// gaussian_scale_test, conditional_product_test, normal_z_test on an exactly normal z.
/// Asymptotic ones: chi_square_test (Pearson; bins pooled to an expected count ≥ min_expected,
/// see docs/testing.md for why the suite pools to ≥ 25), ks_test (Kolmogorov limit law with
/// Stephens' finite-n correction), gaussian_covariance_test (likelihood-ratio, χ² limit).
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Dense>

namespace mppi_jump::test {

struct TestResult {
  double statistic = 0;
  double dof = 0;       ///< degrees of freedom where the null law has them (else 0)
  double p_value = 1;
  std::string detail;   ///< human-readable summary (observed against expected)
};

/// Two-sided p-value of a standard normal statistic z: P(|Z| ≥ |z|).
double normal_two_sided_p(double z);
/// Upper tail P(χ²_dof ≥ x).
double chi_square_upper_p(double x, double dof);
/// Two-sided P for a χ²_dof statistic: 2 min(P(χ² ≤ x), P(χ² ≥ x)), capped at 1.
double chi_square_two_sided_p(double x, double dof);

TestResult normal_z_test(double z, const std::string& what);

/// Exact two-sided binomial test of k successes in n trials with success probability p:
/// 2 min(P(X ≤ k), P(X ≥ k)), capped at 1 (Boost.Math binomial distribution).
TestResult binomial_test(long long k, long long n, double p);

/// Fisher's exact test of independence in the 2x2 table [[a, b], [c, d]] (conditional on the
/// margins, a is hypergeometric): two-sided 2 min(P(A ≤ a), P(A ≥ a)), capped at 1.
TestResult fisher_exact_test(long long a, long long b, long long c, long long d);

/// Bins after pooling: adjacent bins are merged in order until each has expected ≥ min_expected
/// (a short remainder at the end joins the last bin).
struct PooledBins {
  std::vector<double> observed, expected;
};
PooledBins pool_bins(const std::vector<double>& observed, const std::vector<double>& expected,
                     double min_expected);

/// Pearson χ² goodness of fit of counts against expected counts (same total), after pooling;
/// dof = pooled bins − 1 − estimated_parameters. With fewer than 2 pooled bins the result is
/// p = 1 (nothing to test) and detail says so.
TestResult chi_square_test(const std::vector<double>& observed, const std::vector<double>& expected,
                           double min_expected, int estimated_parameters = 0);

/// Kolmogorov–Smirnov test of a sample against a continuous CDF. The p-value is the Kolmogorov
/// limit law Q(λ) = 2 Σ (−1)^{k−1} exp(−2k²λ²) at λ = (√n + 0.12 + 0.11/√n) D (Stephens 1970).
/// Not for lattice data (ties): use chi_square_test there.
TestResult ks_test(std::vector<double> sample, const std::function<double(double)>& cdf);

/// Samples are the columns of `x` (d x n), hypothesised i.i.d. N(0, Σ).
/// Mean: n x̄ᵀ Σ⁻¹ x̄ ~ χ²_d exactly.
TestResult gaussian_mean_test(const Eigen::MatrixXd& x, const Eigen::MatrixXd& sigma);
/// Scale: Σ_i x_iᵀ Σ⁻¹ x_i ~ χ²_{nd} exactly; two-sided (too small or too large a spread).
TestResult gaussian_scale_test(const Eigen::MatrixXd& x, const Eigen::MatrixXd& sigma);
/// Covariance (Wishart) likelihood-ratio test of Σ against the known-mean-zero alternative:
/// with y = L⁻¹x (L Lᵀ = Σ) and S = (1/n) Σ y yᵀ, n (tr S − ln det S − d) → χ²_{d(d+1)/2}.
TestResult gaussian_covariance_test(const Eigen::MatrixXd& x, const Eigen::MatrixXd& sigma);
/// Shape: each component x_k / √Σ_kk against N(0, 1) by KS, Bonferroni over the d components
/// (p = min(1, d · min_k p_k)).
TestResult gaussian_marginals_ks_test(const Eigen::MatrixXd& x, const Eigen::MatrixXd& sigma);
/// Shape: the Mahalanobis distances x_iᵀ Σ⁻¹ x_i against χ²_d by KS.
TestResult mahalanobis_ks_test(const Eigen::MatrixXd& x, const Eigen::MatrixXd& sigma);

/// Independence of two streams a_i, b_i where b_i is hypothesised i.i.d. N(0, 1) independent
/// of a: then Σ a_i b_i / √(Σ a_i²) ~ N(0, 1) exactly, conditionally on a.
TestResult conditional_product_test(const std::vector<double>& a, const std::vector<double>& b);

/// Probability mass functions used as oracles (Boost.Math).
std::vector<double> binomial_pmf(int n, double p);  ///< k = 0..n
/// Geometric on {1, 2, ...}, P(G = g) = (1 − p)^{g−1} p: entry i is P(G = i + 1) for
/// i < g_max − 1 and the last entry is the tail P(G ≥ g_max) (g_max entries, summing to 1).
std::vector<double> geometric_pmf_with_tail(double p, int g_max);

}  // namespace mppi_jump::test
