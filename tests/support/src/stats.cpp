#include "mppi_jump_test/stats.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <boost/math/distributions/binomial.hpp>
#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/hypergeometric.hpp>
#include <boost/math/distributions/normal.hpp>

namespace mppi_jump::test {
namespace bm = boost::math;

double normal_two_sided_p(double z) { return std::erfc(std::abs(z) / std::sqrt(2.0)); }

double chi_square_upper_p(double x, double dof) {
  if (!(x > 0)) return 1.0;
  return bm::cdf(bm::complement(bm::chi_squared(dof), x));
}

double chi_square_two_sided_p(double x, double dof) {
  const bm::chi_squared d(dof);
  const double lower = x > 0 ? bm::cdf(d, x) : 0.0;
  const double upper = x > 0 ? bm::cdf(bm::complement(d, x)) : 1.0;
  return std::min(1.0, 2.0 * std::min(lower, upper));
}

TestResult normal_z_test(double z, const std::string& what) {
  TestResult r;
  r.statistic = z;
  r.p_value = normal_two_sided_p(z);
  std::ostringstream s;
  s << what << ": z = " << z;
  r.detail = s.str();
  return r;
}

TestResult binomial_test(long long k, long long n, double p) {
  TestResult r;
  r.statistic = static_cast<double>(k);
  std::ostringstream s;
  s << k << " of " << n << " (expected " << static_cast<double>(n) * p << ", p = " << p << ")";
  r.detail = s.str();
  if (p <= 0.0) {
    r.p_value = k == 0 ? 1.0 : 0.0;
    return r;
  }
  if (p >= 1.0) {
    r.p_value = k == n ? 1.0 : 0.0;
    return r;
  }
  const bm::binomial d(static_cast<double>(n), p);
  const double lower = bm::cdf(d, static_cast<double>(k));
  const double upper = k == 0 ? 1.0 : bm::cdf(bm::complement(d, static_cast<double>(k - 1)));
  r.p_value = std::min(1.0, 2.0 * std::min(lower, upper));
  return r;
}

TestResult fisher_exact_test(long long a, long long b, long long c, long long d) {
  TestResult r;
  r.statistic = static_cast<double>(a);
  const long long total = a + b + c + d, row = a + b, col = a + c;
  const double expected = total > 0 ? static_cast<double>(row) * col / total : 0.0;
  std::ostringstream s;
  s << "both " << a << " (independence predicts " << expected << "; table " << a << " " << b << " / " << c
    << " " << d << ")";
  r.detail = s.str();
  if (row == 0 || col == 0 || row == total || col == total) {
    r.p_value = 1.0;
    return r;
  }
  const bm::hypergeometric_distribution<double> h(static_cast<unsigned>(col), static_cast<unsigned>(row),
                                                   static_cast<unsigned>(total));
  const double lower = bm::cdf(h, static_cast<unsigned>(a));
  const double upper = a == 0 ? 1.0 : bm::cdf(bm::complement(h, static_cast<unsigned>(a - 1)));
  r.p_value = std::min(1.0, 2.0 * std::min(lower, upper));
  return r;
}

PooledBins pool_bins(const std::vector<double>& observed, const std::vector<double>& expected,
                     double min_expected) {
  PooledBins out;
  double o = 0, e = 0;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    o += observed[i];
    e += expected[i];
    if (e >= min_expected) {
      out.observed.push_back(o);
      out.expected.push_back(e);
      o = e = 0;
    }
  }
  if (e > 0 || o > 0) {
    if (out.expected.empty()) {
      out.observed.push_back(o);
      out.expected.push_back(e);
    } else {
      out.observed.back() += o;
      out.expected.back() += e;
    }
  }
  return out;
}

TestResult chi_square_test(const std::vector<double>& observed, const std::vector<double>& expected,
                           double min_expected, int estimated_parameters) {
  const PooledBins b = pool_bins(observed, expected, min_expected);
  TestResult r;
  double x2 = 0;
  for (std::size_t i = 0; i < b.expected.size(); ++i) {
    const double d = b.observed[i] - b.expected[i];
    x2 += d * d / b.expected[i];
  }
  r.statistic = x2;
  r.dof = static_cast<double>(b.expected.size()) - 1.0 - estimated_parameters;
  std::ostringstream s;
  s << "chi2 = " << x2 << " on " << r.dof << " dof (" << b.expected.size()
    << " pooled bins, min expected " << min_expected << ")";
  if (r.dof < 1) {
    r.p_value = 1.0;
    s << " -- fewer than 2 bins, nothing to test";
  } else {
    r.p_value = chi_square_upper_p(x2, r.dof);
  }
  r.detail = s.str();
  return r;
}

namespace {
double kolmogorov_q(double lambda) {
  if (lambda < 0.2) return 1.0;
  double sum = 0;
  for (int k = 1; k <= 100; ++k) {
    const double term = std::exp(-2.0 * k * k * lambda * lambda);
    sum += (k % 2 == 1 ? term : -term);
    if (term < 1e-300) break;
  }
  return std::clamp(2.0 * sum, 0.0, 1.0);
}
}  // namespace

TestResult ks_test(std::vector<double> sample, const std::function<double(double)>& cdf) {
  std::sort(sample.begin(), sample.end());
  const double n = static_cast<double>(sample.size());
  double d = 0;
  for (std::size_t i = 0; i < sample.size(); ++i) {
    const double f = cdf(sample[i]);
    d = std::max({d, (static_cast<double>(i) + 1.0) / n - f, f - static_cast<double>(i) / n});
  }
  TestResult r;
  r.statistic = d;
  const double sn = std::sqrt(n);
  r.p_value = sample.empty() ? 1.0 : kolmogorov_q((sn + 0.12 + 0.11 / sn) * d);
  std::ostringstream s;
  s << "KS D = " << d << " with n = " << sample.size();
  r.detail = s.str();
  return r;
}

namespace {
Eigen::MatrixXd whiten(const Eigen::MatrixXd& x, const Eigen::MatrixXd& sigma) {
  const Eigen::LLT<Eigen::MatrixXd> llt(sigma);
  return llt.matrixL().solve(x);
}
}  // namespace

TestResult gaussian_mean_test(const Eigen::MatrixXd& x, const Eigen::MatrixXd& sigma) {
  const Eigen::MatrixXd y = whiten(x, sigma);
  const double n = static_cast<double>(x.cols());
  const Eigen::VectorXd mean = y.rowwise().mean();
  TestResult r;
  r.statistic = n * mean.squaredNorm();
  r.dof = static_cast<double>(x.rows());
  r.p_value = x.cols() == 0 ? 1.0 : chi_square_upper_p(r.statistic, r.dof);
  std::ostringstream s;
  s << "n xbar' S^-1 xbar = " << r.statistic << " ~ chi2_" << r.dof << " (n = " << x.cols() << ")";
  r.detail = s.str();
  return r;
}

TestResult gaussian_scale_test(const Eigen::MatrixXd& x, const Eigen::MatrixXd& sigma) {
  const Eigen::MatrixXd y = whiten(x, sigma);
  TestResult r;
  r.statistic = y.squaredNorm();
  r.dof = static_cast<double>(x.rows() * x.cols());
  r.p_value = x.cols() == 0 ? 1.0 : chi_square_two_sided_p(r.statistic, r.dof);
  std::ostringstream s;
  s << "sum of Mahalanobis^2 / dof = " << r.statistic / std::max(1.0, r.dof)
    << " (expected 1, dof " << r.dof << ")";
  r.detail = s.str();
  return r;
}

TestResult gaussian_covariance_test(const Eigen::MatrixXd& x, const Eigen::MatrixXd& sigma) {
  const Eigen::MatrixXd y = whiten(x, sigma);
  const double n = static_cast<double>(x.cols());
  const double d = static_cast<double>(x.rows());
  const Eigen::MatrixXd s_hat = y * y.transpose() / n;
  const Eigen::LLT<Eigen::MatrixXd> llt(s_hat);
  double log_det = 0;
  for (Eigen::Index i = 0; i < s_hat.rows(); ++i) log_det += 2.0 * std::log(llt.matrixL()(i, i));
  TestResult r;
  r.statistic = n * (s_hat.trace() - log_det - d);
  r.dof = d * (d + 1) / 2;
  r.p_value = chi_square_upper_p(r.statistic, r.dof);
  std::ostringstream s;
  s << "LRT " << r.statistic << " ~ chi2_" << r.dof << "; whitened sample covariance diag "
    << s_hat.diagonal().transpose() << ", max |offdiag| "
    << (s_hat - Eigen::MatrixXd(s_hat.diagonal().asDiagonal())).cwiseAbs().maxCoeff();
  r.detail = s.str();
  return r;
}

TestResult gaussian_marginals_ks_test(const Eigen::MatrixXd& x, const Eigen::MatrixXd& sigma) {
  TestResult worst;
  worst.p_value = 1.0;
  double min_p = 1.0;
  const bm::normal standard;
  std::ostringstream s;
  for (Eigen::Index k = 0; k < x.rows(); ++k) {
    const double sd = std::sqrt(sigma(k, k));
    std::vector<double> z(static_cast<std::size_t>(x.cols()));
    for (Eigen::Index i = 0; i < x.cols(); ++i) z[static_cast<std::size_t>(i)] = x(k, i) / sd;
    const TestResult r = ks_test(std::move(z), [&](double v) { return bm::cdf(standard, v); });
    s << "[" << k << "] " << r.detail << " p = " << r.p_value << "; ";
    if (r.p_value <= min_p) {
      min_p = r.p_value;
      worst.statistic = r.statistic;
    }
  }
  worst.p_value = std::min(1.0, static_cast<double>(x.rows()) * min_p);
  worst.detail = s.str() + "Bonferroni over components";
  return worst;
}

TestResult mahalanobis_ks_test(const Eigen::MatrixXd& x, const Eigen::MatrixXd& sigma) {
  const Eigen::MatrixXd y = whiten(x, sigma);
  std::vector<double> d2(static_cast<std::size_t>(x.cols()));
  for (Eigen::Index i = 0; i < x.cols(); ++i) d2[static_cast<std::size_t>(i)] = y.col(i).squaredNorm();
  const bm::chi_squared chi(static_cast<double>(x.rows()));
  TestResult r = ks_test(std::move(d2), [&](double v) { return v <= 0 ? 0.0 : bm::cdf(chi, v); });
  r.detail = "Mahalanobis^2 against chi2_" + std::to_string(x.rows()) + ": " + r.detail;
  return r;
}

TestResult conditional_product_test(const std::vector<double>& a, const std::vector<double>& b) {
  double ab = 0, aa = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ab += a[i] * b[i];
    aa += a[i] * a[i];
  }
  const double z = aa > 0 ? ab / std::sqrt(aa) : 0.0;
  TestResult r = normal_z_test(z, "sum a b / sqrt(sum a^2) over " + std::to_string(a.size()));
  return r;
}

std::vector<double> binomial_pmf(int n, double p) {
  std::vector<double> pmf(static_cast<std::size_t>(n) + 1);
  const bm::binomial d(n, p);
  for (int k = 0; k <= n; ++k) pmf[static_cast<std::size_t>(k)] = bm::pdf(d, k);
  return pmf;
}

std::vector<double> geometric_pmf_with_tail(double p, int g_max) {
  std::vector<double> pmf(static_cast<std::size_t>(g_max));
  for (int g = 1; g < g_max; ++g) pmf[static_cast<std::size_t>(g - 1)] = std::pow(1.0 - p, g - 1) * p;
  pmf[static_cast<std::size_t>(g_max - 1)] = std::pow(1.0 - p, g_max - 1);
  return pmf;
}

}  // namespace mppi_jump::test
