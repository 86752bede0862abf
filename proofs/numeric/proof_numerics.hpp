#pragma once
/// Helpers for the numeric proofs: quadrature over the real line and the plane (Boost.Math),
/// Gaussian densities, and the Eq. (42) densities restated independently of reference/.
/// Test-only; never linked into product code.
#include <boost/math/quadrature/gauss_kronrod.hpp>
#include <boost/math/quadrature/sinh_sinh.hpp>
#include <boost/math/constants/constants.hpp>

#include <Eigen/Dense>

#include <cmath>
#include <limits>

namespace mppi_jump::proofs {

inline constexpr double kPi = boost::math::constants::pi<double>();

/// ∫_ℝ f, by adaptive 61-point Gauss–Kronrod on (−∞, ∞) (Boost maps the line to (−1, 1)).
/// Every integrand here is a Gaussian times something of at most exponential-quadratic growth;
/// the requested relative tolerance is 1e-13 and the estimated error is returned in *error.
template <class F>
double integrate_line(F f, double* error = nullptr) {
  double err = 0;
  const double inf = std::numeric_limits<double>::infinity();
  double v = boost::math::quadrature::gauss_kronrod<double, 61>::integrate(f, -inf, inf, 15, 1e-13,
                                                                         &err);
  if (error) *error = err;
  return v;
}

/// ∫_ℝ² f(x, y) dx dy by nesting integrate_line (the inner error is folded into the outer).
template <class F>
double integrate_plane(F f) {
  return integrate_line([&](double y) { return integrate_line([&](double x) { return f(x, y); }); });
}

inline double normal_pdf(double x, double mean, double var) {
  return std::exp(-0.5 * (x - mean) * (x - mean) / var) / std::sqrt(2 * kPi * var);
}

/// density × rest, with 0 × ∞ = 0: quadrature on (−∞, ∞) evaluates far into the tails, where
/// a Gaussian density underflows to 0 while a likelihood ratio exp(linear) overflows.
inline double weighted(double density, double rest) { return density == 0 ? 0.0 : density * rest; }

/// log N(u; μ, Σ) for u ∈ ℝ^m, with the normaliser (2π)^dim_in_normaliser (m for the corrected
/// Eq. 42; the printed Eq. 42 uses n, the state dimension: docs/errata.md E9).
inline double gaussian_log_density(const Eigen::VectorXd& u, const Eigen::VectorXd& mean,
                                   const Eigen::MatrixXd& cov, int dim_in_normaliser) {
  Eigen::LLT<Eigen::MatrixXd> llt(cov);
  const Eigen::VectorXd d = llt.matrixL().solve(u - mean);
  const double logdet = 2 * llt.matrixL().toDenseMatrix().diagonal().array().log().sum();
  return -0.5 * d.squaredNorm() - 0.5 * (dim_in_normaliser * std::log(2 * kPi) + logdet);
}

/// Eq. (42) with the jump indicator known: the joint density of (u_j, I_j),
/// p(u, I) = [I ν Δt N(u; μ, Σ_D + Σ_J) + (1 − I)(1 − ν Δt) N(u; μ, Σ_D)] (docs/errata.md E9).
inline double joint_log_density(const Eigen::VectorXd& u, bool jump, const Eigen::VectorXd& mean,
                                const Eigen::MatrixXd& sigma_d, const Eigen::MatrixXd& sigma_j,
                                double jump_probability, int dim_in_normaliser) {
  if (jump)
    return std::log(jump_probability) +
           gaussian_log_density(u, mean, sigma_d + sigma_j, dim_in_normaliser);
  return std::log1p(-jump_probability) + gaussian_log_density(u, mean, sigma_d, dim_in_normaliser);
}

/// The marginal of u_j: the mixture ν Δt N(μ, Σ_D + Σ_J) + (1 − ν Δt) N(μ, Σ_D), by log-sum-exp.
inline double mixture_log_density(const Eigen::VectorXd& u, const Eigen::VectorXd& mean,
                                  const Eigen::MatrixXd& sigma_d, const Eigen::MatrixXd& sigma_j,
                                  double jump_probability, int dim_in_normaliser) {
  const double a = joint_log_density(u, true, mean, sigma_d, sigma_j, jump_probability,
                                     dim_in_normaliser);
  const double b = joint_log_density(u, false, mean, sigma_d, sigma_j, jump_probability,
                                     dim_in_normaliser);
  const double hi = std::max(a, b);
  return hi + std::log(std::exp(a - hi) + std::exp(b - hi));
}

}  // namespace mppi_jump::proofs
