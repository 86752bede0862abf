// Eq. (12), (13), (20), (33) by quadrature on one Euler step; errata E1, E3, E13.
//
// One step of Eq. (2) (measure Q) and Eq. (6) (measure P) from the same state, scalar:
//   Q: y = g u Δt + b ε √Δt, ε ~ N(0, c σ²);    P: y = b ε₀ √Δt, ε₀ ~ N(0, σ²),
// y = x_{t+Δt} − x_t − f Δt. Both laws are Gaussian, so expectations are one-dimensional
// integrals, done with Boost.Math's Gauss–Kronrod on (−∞, ∞) to ~1e-13.
// With Σ = b² σ² (E1): 𝒢 = g²/Σ, ℬ = g b/Σ, BᵀΣ⁻¹B = 1/σ², K = g/b.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "proof_numerics.hpp"

namespace {

using mppi_jump::proofs::integrate_line;
using mppi_jump::proofs::integrate_plane;
using mppi_jump::proofs::normal_pdf;
using mppi_jump::proofs::weighted;

struct Step {
  double g = 1.3, b = 0.8, sigma2 = 0.5, u = 1.7, dt = 0.1, c = 1.0;
  double Sigma() const { return b * b * sigma2; }  // E1: B Σ_D Bᵀ
  double calG() const { return g * g / Sigma(); }  // Eq. (23)
  double calB() const { return g * b / Sigma(); }  // Eq. (24)
  double K() const { return g / b; }
};

/// Eq. (20) with dw⁰ = K u Δt + ε √Δt (the P-Brownian increment that produces the Q-sample).
double dPdQ_eq20(const Step& s, double eps, double calG, double calB) {
  const double dw0 = s.K() * s.u * s.dt + eps * std::sqrt(s.dt);
  return std::exp(0.5 * s.u * calG * s.u * s.dt - s.u * calB * dw0);
}

TEST(Girsanov, Eq12Eq20RatioHasExpectationOne) {
  for (double sigma2 : {0.5, 1.0, 3.0}) {
    Step s;
    s.sigma2 = sigma2;
    // E_Q[dP/dQ] = 1, integrating over the Q-noise ε ~ N(0, σ²)
    const double eq = integrate_line([&](double e) {
      return weighted(normal_pdf(e, 0, s.sigma2), dPdQ_eq20(s, e, s.calG(), s.calB()));
    });
    EXPECT_NEAR(eq, 1.0, 1e-11) << "sigma2 = " << sigma2;
    // E_P[dQ/dP] = 1 with Eq. (12) in terms of dw¹ = dw⁰ − K u Δt, ε₀ ~ N(0, σ²)
    const double ep = integrate_line([&](double e0) {
      const double dw1 = e0 * std::sqrt(s.dt) - s.K() * s.u * s.dt;
      return weighted(normal_pdf(e0, 0, s.sigma2),
                      std::exp(0.5 * s.u * s.calG() * s.u * s.dt + s.u * s.calB() * dw1));
    });
    EXPECT_NEAR(ep, 1.0, 1e-11) << "sigma2 = " << sigma2;
  }
}

TEST(Girsanov, Eq12PointwiseEqualsDensityRatio) {
  Step s;
  for (double y : {-1.0, -0.2, 0.0, 0.3, 2.0}) {
    const double q = normal_pdf(y, s.g * s.u * s.dt, s.Sigma() * s.dt);
    const double p = normal_pdf(y, 0, s.Sigma() * s.dt);
    const double dw1 = (y - s.g * s.u * s.dt) / s.b;
    const double eq12 = std::exp(0.5 * s.u * s.calG() * s.u * s.dt + s.u * s.calB() * dw1);
    EXPECT_NEAR(eq12, q / p, 1e-12 * (q / p));
  }
}

TEST(Girsanov, E1PrintedSigmaIsNotALikelihoodRatio) {
  // E1: with Σ = B Bᵀ (ignoring Σ_D = σ² ≠ 1) the "ratio" of Eq. (20) does not integrate to 1.
  Step s;
  s.sigma2 = 0.5;
  const double printed_calG = s.g * s.g / (s.b * s.b), printed_calB = s.g / s.b;
  const double eq = integrate_line([&](double e) {
    return weighted(normal_pdf(e, 0, s.sigma2), dPdQ_eq20(s, e, printed_calG, printed_calB));
  });
  std::printf("E1: E_Q[dP/dQ] with the printed Sigma = B B^T: %.6f (should be 1)\n", eq);
  EXPECT_GT(std::abs(eq - 1.0), 1e-2) << "E_Q[dP/dQ] with printed Sigma = " << eq;
}

TEST(Girsanov, Eq13KlDivergence) {
  Step s;
  const double kl = integrate_line([&](double e) {
    return weighted(normal_pdf(e, 0, s.sigma2), -std::log(dPdQ_eq20(s, e, s.calG(), s.calB())));
  });
  const double eq13 = 0.5 * s.u * s.calG() * s.u * s.dt;
  // closed-form KL(N(m, v) ‖ N(0, v)) = m²/(2v)
  const double mean = s.g * s.u * s.dt, var = s.Sigma() * s.dt;
  EXPECT_NEAR(kl, eq13, 1e-12);
  EXPECT_NEAR(eq13, mean * mean / (2 * var), 1e-14);
}

// ---- Eq. (33), erratum E3: importance sampling with exploration c ----------------------------

/// Corrected Eq. (33) (E3), per step: dP/dQ = c^{1/2} exp(−(½uᵀ𝒢uΔt + uᵀℬε√Δt + ½(1−c⁻¹)εᵀBᵀΣ⁻¹Bε)).
double dPdQ_corrected(const Step& s, double eps) {
  return std::sqrt(s.c) * std::exp(-(0.5 * s.u * s.calG() * s.u * s.dt +
                                     s.u * s.calB() * eps * std::sqrt(s.dt) +
                                     0.5 * (1 - 1 / s.c) * eps * eps / s.sigma2));
}
/// Eq. (33) as printed: exp(−½(uᵀ𝒢uΔt + uᵀℬε√Δt + (1−c⁻¹)εᵀBᵀΣ⁻¹Bε Δt)).
double dPdQ_printed(const Step& s, double eps) {
  return std::exp(-0.5 * (s.u * s.calG() * s.u * s.dt + s.u * s.calB() * eps * std::sqrt(s.dt) +
                          (1 - 1 / s.c) * eps * eps / s.sigma2 * s.dt));
}

struct IsResult {
  double total, self_normalised_mean, self_normalised_second;
};

template <class W>
IsResult importance_sample(const Step& s, W weight) {
  auto y_of = [&](double e) { return s.g * s.u * s.dt + s.b * e * std::sqrt(s.dt); };
  auto eq = [&](auto h) {
    return integrate_line([&](double e) { return weighted(normal_pdf(e, 0, s.c * s.sigma2), weight(e) * h(y_of(e))); });
  };
  const double z = eq([](double) { return 1.0; });
  return {z, eq([](double y) { return y; }) / z, eq([](double y) { return y * y; }) / z};
}

TEST(ImportanceSampling, E3CorrectedEq33IsExactAndPrintedIsNot) {
  for (double c : {0.5, 2.0, 10.0}) {
    Step s;
    s.c = c;
    s.sigma2 = 1.0;
    s.u = 2.5;
    // E_P[y] = 0 and E_P[y²] = b² σ² Δt under the uncontrolled step
    const double p_mean = 0.0, p_second = s.b * s.b * s.sigma2 * s.dt;
    const IsResult ok = importance_sample(s, [&](double e) { return dPdQ_corrected(s, e); });
    EXPECT_NEAR(ok.total, 1.0, 1e-11) << "c = " << c;
    EXPECT_NEAR(ok.self_normalised_mean, p_mean, 1e-11) << "c = " << c;
    EXPECT_NEAR(ok.self_normalised_second, p_second, 1e-11) << "c = " << c;
    const IsResult bad = importance_sample(s, [&](double e) { return dPdQ_printed(s, e); });
    std::printf("E3 c = %g: E_P[y], E_P[y^2] = %.6f, %.6f; corrected IS %.6f, %.6f; printed IS %.6f, %.6f\n",
                c, p_mean, p_second, ok.self_normalised_mean, ok.self_normalised_second,
                bad.self_normalised_mean, bad.self_normalised_second);
    EXPECT_GT(std::abs(bad.self_normalised_mean - p_mean) + std::abs(bad.self_normalised_second - p_second),
              1e-3)
        << "printed Eq. 33 should bias the self-normalised estimate, c = " << c;
  }
}

// ---- E13: which noise enters the importance-sampling terms when there are jumps ---------------

TEST(ImportanceSampling, E13BrownianOnlyRatioIsExactWithJumps) {
  // B = G = H = 1 (noise coordinates), Algorithm 1's scaling: y = u Δt + (ε + I ε_J) √Δt under Q,
  // y = (ε₀ + I ε_J) √Δt under P, with the same jump law (γ^J = γ^M = 1).
  Step s;
  s.g = s.b = 1.0;
  s.sigma2 = 1.0;
  s.u = 1.0;
  s.c = 2.0;
  const double p_jump = 0.3, sigmaJ2 = 4.0;
  auto y_q = [&](double e, double ej, int I) { return s.u * s.dt + (e + I * ej) * std::sqrt(s.dt); };

  // E_P[h(y)]: y is N(0, (σ² + I σ_J²) Δt) given I
  auto ep = [&](int moment) {
    double v = 0;
    for (int I = 0; I <= 1; ++I) {
      const double var = (s.sigma2 + I * sigmaJ2) * s.dt;
      v += (I ? p_jump : 1 - p_jump) * (moment == 1 ? 0.0 : var);
    }
    return v;
  };
  // E_Q[h(y) w(ε, η)] summed over I, with the mark integrated out for I = 1
  auto eq = [&](auto w, auto h) {
    double v = (1 - p_jump) * integrate_line([&](double e) {
      return weighted(normal_pdf(e, 0, s.c * s.sigma2), w(e, e) * h(y_q(e, 0, 0)));
    });
    v += p_jump * integrate_plane([&](double e, double ej) {
      return weighted(normal_pdf(e, 0, s.c * s.sigma2) * normal_pdf(ej, 0, sigmaJ2),
                      w(e, e + ej) * h(y_q(e, ej, 1)));
    });
    return v;
  };
  auto w_brownian = [&](double e, double /*eta*/) { return dPdQ_corrected(s, e); };
  auto w_algorithm1 = [&](double /*e*/, double eta) { return dPdQ_corrected(s, eta); };
  auto one = [](double) { return 1.0; };
  auto lin = [](double y) { return y; };
  auto sq = [](double y) { return y * y; };

  EXPECT_NEAR(eq(w_brownian, one), 1.0, 1e-9);
  EXPECT_NEAR(eq(w_brownian, lin), ep(1), 1e-9);
  EXPECT_NEAR(eq(w_brownian, sq), ep(2), 1e-9);

  const double z = eq(w_algorithm1, one);
  const double bias = std::abs(eq(w_algorithm1, lin) / z - ep(1)) + std::abs(eq(w_algorithm1, sq) / z - ep(2));
  std::printf("E13: E_P[y], E_P[y^2] = %.6f, %.6f; Algorithm-1 (eta) IS %.6f, %.6f\n", ep(1), ep(2),
              eq(w_algorithm1, lin) / z, eq(w_algorithm1, sq) / z);
  EXPECT_GT(bias, 1e-3) << "Algorithm 1's eta-based q~ is not the likelihood ratio when jumps occur";
}

}  // namespace
