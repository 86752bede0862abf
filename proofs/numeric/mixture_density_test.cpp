// Eq. (41)-(42) by quadrature, 1-D and 2-D; erratum E9.
//
// Eq. (42) with u_j ∈ ℝ^m: the joint density p(u, I) sums over I and integrates over u to 1, the
// marginal mixture integrates to 1, its covariance is Σ_D + ν Δt Σ_J, and the printed (2π)^n
// normaliser (n the state dimension) gives (2π)^{(m−n)/2} instead of 1 when m ≠ n.
#include <gtest/gtest.h>

#include <cmath>

#include "proof_numerics.hpp"

namespace {

using namespace mppi_jump::proofs;
using Eigen::MatrixXd;
using Eigen::VectorXd;

VectorXd v1(double a) { return VectorXd::Constant(1, a); }
VectorXd v2(double a, double b) { return (VectorXd(2) << a, b).finished(); }

TEST(MixtureDensity, Eq42OneDimensionalIntegratesToOne) {
  const VectorXd mu = v1(0.4);
  const MatrixXd sd = MatrixXd::Constant(1, 1, 0.3), sj = MatrixXd::Constant(1, 1, 2.0);
  for (double p : {0.0025, 0.05, 0.25}) {
    const double mix = integrate_line([&](double u) {
      return std::exp(mixture_log_density(v1(u), mu, sd, sj, p, 1));
    });
    EXPECT_NEAR(mix, 1.0, 1e-12) << p;
    const double with_jump = integrate_line([&](double u) {
      return std::exp(joint_log_density(v1(u), true, mu, sd, sj, p, 1));
    });
    const double without = integrate_line([&](double u) {
      return std::exp(joint_log_density(v1(u), false, mu, sd, sj, p, 1));
    });
    EXPECT_NEAR(with_jump, p, 1e-12);          // the I = 1 branch alone is not a density (E9)
    EXPECT_NEAR(without, 1 - p, 1e-12);
    EXPECT_NEAR(with_jump + without, 1.0, 1e-12);
    const double var = integrate_line([&](double u) {
      return (u - mu(0)) * (u - mu(0)) * std::exp(mixture_log_density(v1(u), mu, sd, sj, p, 1));
    });
    EXPECT_NEAR(var, sd(0, 0) + p * sj(0, 0), 1e-11);
  }
}

TEST(MixtureDensity, E9PrintedNormaliserFailsWhenMNotN) {
  const VectorXd mu = v1(0.0);
  const MatrixXd sd = MatrixXd::Constant(1, 1, 0.3), sj = MatrixXd::Constant(1, 1, 2.0);
  const int m = 1;
  for (int n : {2, 4}) {  // cartpole: n = 4, m = 1
    const double printed = integrate_line([&](double u) {
      return std::exp(mixture_log_density(v1(u), mu, sd, sj, 0.05, n));
    });
    EXPECT_NEAR(printed, std::pow(2 * kPi, 0.5 * (m - n)), 1e-12);
    EXPECT_GT(std::abs(printed - 1.0), 0.5);
  }
}

TEST(MixtureDensity, Eq42TwoDimensionalIntegratesToOne) {
  const VectorXd mu = v2(0.3, -0.2);
  MatrixXd sd(2, 2), sj(2, 2);
  sd << 0.5, 0.1, 0.1, 0.3;
  sj << 2.0, -0.4, -0.4, 1.0;
  const double p = 0.05;
  auto dens = [&](int dim) {
    return [&, dim](double a, double b) {
      return std::exp(mixture_log_density(v2(a, b), mu, sd, sj, p, dim));
    };
  };
  EXPECT_NEAR(integrate_plane(dens(2)), 1.0, 1e-10);
  EXPECT_NEAR(integrate_plane(dens(4)), 1.0 / (2 * kPi), 1e-10);  // printed (2π)^n, n = 4 (E9)
  const double cov01 = integrate_plane([&](double a, double b) {
    return (a - mu(0)) * (b - mu(1)) * std::exp(mixture_log_density(v2(a, b), mu, sd, sj, p, 2));
  });
  EXPECT_NEAR(cov01, sd(0, 1) + p * sj(0, 1), 1e-10);
}

TEST(MixtureDensity, Eq41ProductOfStepsIntegratesToOne) {
  // Eq. (41) for N = 2 steps, m = 1: p(u0, u1) = p(u0) p(u1).
  const MatrixXd sd = MatrixXd::Constant(1, 1, 0.3), sj = MatrixXd::Constant(1, 1, 2.0);
  const double v = integrate_plane([&](double a, double b) {
    return std::exp(mixture_log_density(v1(a), v1(0.1), sd, sj, 0.1, 1) +
                    mixture_log_density(v1(b), v1(-0.5), sd, sj, 0.1, 1));
  });
  EXPECT_NEAR(v, 1.0, 1e-10);
}

}  // namespace
