#pragma once
/// Closed-form expected one-step updates for the linear-quadratic problem with horizon N = 1
/// and terminal cost only (issue 3, part 3).
///
/// With B = H = G (so 𝒢⁻¹ℬ = I) and N = 1 the sampled control perturbation is δ = η/√Δt and
/// the terminal state is x₁ = b + M δ with b = x₀ + (A x₀ + G u)Δt and M = G Δt. Each sample's
/// unnormalised weight ω = exp(−J/λ) (J = S for the stochastic-gradient law, J = S̃ for the
/// information-theoretic law) is the exponential of a quadratic in δ,
///     ln ω = −½ δᵀ A_q δ − gᵀ δ − h,
///     A_q = MᵀWM + [IS] (1 − c⁻¹) Δt Σ_D⁻¹,  g = MᵀW b + [IS] Δt Σ_D⁻¹ u,
///     h = ½ bᵀW b + [IS] ½ Δt uᵀΣ_D⁻¹u,       W = Q_f / λ
/// (Eq. 34-35 with R = λΣ_D⁻¹, ℬ = Σ_D⁻¹ for K = I; docs/errata.md E1, E3). δ is drawn from the
/// two-component mixture (1 − νΔt) N(0, Σ₀) + νΔt N(0, Σ₁), Σ₀ = cΣ_D/Δt,
/// Σ₁ = (cΣ_D + s²Σ_J/Δt)/Δt (s = √Δt for Algorithm 1's scaling, 1 for Eq. 2's; errata E6, E13).
/// Each branch is a Gaussian integral: P_b = Σ_b⁻¹ + A_q, μ_b = −P_b⁻¹ g and evidence
/// Z_b = |Σ_b P_b|^{−½} exp(½ gᵀP_b⁻¹g − h); the expected weighted mean of δ is the mixture
///     μ̄ = Σ_b π_b Z_b μ_b / Σ_b π_b Z_b,
/// and the self-normalised estimator Σ_m w_m δ_m over M samples is asymptotically normal with
/// covariance V/M, V = E[ω² (δ − μ̄)(δ − μ̄)ᵀ] / E[ω]² (delta method), computed the same way
/// with ω² in place of ω.
///
/// Information-theoretic law without jumps: the weighted measure on v = u + δ is
/// N(v; 0, Σ_D/Δt) exp(−S(v)/λ) whatever u and c are, so u + μ̄ is the Gaussian posterior mean
/// v* = −(Δt Σ_D⁻¹ + MᵀWM)⁻¹ MᵀW (x₀ + A x₀ Δt): the expected map is constant (affine with
/// slope 0), its fixed point is v* and its contraction rate is 0 (one step).
/// Stochastic-gradient law without jumps: μ̄ = −P₀⁻¹MᵀW(b₀ + Mμ), so the expected iteration
/// μ ← μ + α μ̄ is affine with slope I − α P₀⁻¹MᵀWM and fixed point μ* = −M⁻¹b₀ (G invertible).
#include "mppi_jump/noise.hpp"
#include "mppi_jump/update.hpp"

namespace mppi_jump::test {

struct OneStepProblem {
  Matrix A, G, Q_final;  ///< n x n each, G invertible; B = H = G; running cost Q = 0
  Vector x0;
  Vector u;              ///< the nominal control (u of Eq. 36, μ of Eq. 49)
  double dt = 0.05;
  double lambda = 1.0;
  double exploration = 1.0;  ///< c
  double nu_dt = 0.0;        ///< jump probability per step
  Matrix sigma_d, sigma_j;
  JumpScaling scaling = JumpScaling::algorithm1;
};

struct ExpectedUpdate {
  Vector mean_shift;          ///< μ̄ = E[ω δ] / E[ω]
  Matrix asymptotic_covariance;  ///< V: Σ w δ over M samples has covariance ≈ V / M
  double ess_fraction = 0;    ///< E[ω]² / E[ω²]: the asymptotic effective sample size over M
};

ExpectedUpdate expected_one_step(const OneStepProblem& problem, UpdateLaw law);

/// v* above: the fixed point of the information-theoretic iteration without jumps.
Vector gaussian_posterior_control(const OneStepProblem& problem);

/// (x − μ)ᵀ (V/M)⁻¹ (x − μ): χ²_n under the CLT.
double clt_chi_square(const Vector& estimate, const ExpectedUpdate& expected, double samples);

}  // namespace mppi_jump::test
